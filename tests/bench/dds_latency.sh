#!/usr/bin/env bash
# Round-trip latency of a WheelState-sized sample through chassis::dds, beside
# Cyclone DDS's own `ddsperf ping`/`pong` with the same payload size, measured
# in one run. Configurations run in interleaved rounds (round 1: every
# configuration once, round 2: again, ...), so machine noise hits all alike;
# each configuration has its own DDS domain id, every process a timeout, and
# everything started here is stopped on exit.
#
#   tests/bench/dds_latency.sh [--build DIR] [--rounds R] [--samples N] [--warmup N]
#                              [--ddsperf-seconds S] [--rate-hz R] [--pin] [--fastdds-xml FILE]
#                              [--qos reliable|best-effort] [--only LIST] [--keep DIR]
#
#   --build DIR         build tree with tests/dds_latency (default: <repo>/build)
#   --rounds R          interleaved rounds (default 3)
#   --samples N         measured round trips per run of ours (default 20000)
#   --warmup N          round trips discarded first (default 2000)
#   --ddsperf-seconds S ddsperf's run time; its first second is discarded (default 6)
#   --rate-hz R         one ping every 1/R s (both tools) instead of the next
#                       ping as soon as the pong is back (default)
#   --pin               ping on CPU 0, pong on CPU 1 (ddsperf through taskset)
#   --qos Q             reliable (default: our setpoint profile, ddsperf's
#                       default) or best-effort (our state profile, the one
#                       WheelState travels with; ddsperf -u)
#   --fastdds-xml FILE  Fast DDS profiles for our Fast DDS processes instead of
#                       deploy/dds/fastdds.xml (e.g. a shared-memory variant)
#   --only LIST         comma-separated subset of: ddsperf,cyc-cyc,fast-fast,fast-cyc,cyc-fast
#                       (the default), fast-shm, fast-stock, and the DDS
#                       Security twins cyc-cyc-signed, cyc-cyc-encrypted,
#                       fast-fast-signed, fast-fast-encrypted. fast-shm and
#                       fast-stock are fast-fast with variants of the Fast DDS
#                       profiles made here from deploy/dds/fastdds.xml:
#                       shared-memory transport added; writer tuning removed
#                       (Fast DDS's default writer timing). The secured ones run
#                       ping and pong each with an identity of a keystore that
#                       chassis-security provisions here, the payload signed
#                       (--state signed) or encrypted (as shipped), the
#                       submessages signed with origin authentication
#                       (docs/security.md); their ratio column is also given
#                       against their unsecured twin.
#   --keep DIR          keep every process's output in DIR
#
# Exit status: 0 when every run produced figures, 1 when one failed (its output
# is printed), 64 for bad arguments, 77 when ddsperf is not installed.
#
# ddsperf prints one line per second with percentiles of (pong time - ping
# time) / 2, i.e. half the round trip; this script doubles them, and takes a
# run's figure as the median over its seconds. Ours are full round trips over
# all samples of the run. Both Cyclone sides read deploy/dds/cyclonedds.xml.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
build="$repo/build"
rounds=3
samples=20000
warmup=2000
dp_seconds=6
rate_hz=0
pin=0
fastdds_xml=""
only="ddsperf,cyc-cyc,fast-fast,fast-cyc,cyc-fast"
keep=""
qos=reliable

die() { echo "dds_latency.sh: $*" >&2; exit 64; }
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --samples) samples=$2; shift 2 ;;
    --warmup) warmup=$2; shift 2 ;;
    --ddsperf-seconds) dp_seconds=$2; shift 2 ;;
    --rate-hz) rate_hz=$2; shift 2 ;;
    --pin) pin=1; shift ;;
    --fastdds-xml) fastdds_xml=$(realpath "$2"); shift 2 ;;
    --only) only=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    --qos) qos=$2; shift 2 ;;
    -h|--help) sed -n '2,40p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (try --help)" ;;
  esac
done
[[ $qos == reliable || $qos == best-effort ]] || die "--qos: expected reliable or best-effort, got '$qos'"
dp_qos=()
[[ $qos == best-effort ]] && dp_qos=(-u)
[[ $dp_seconds -ge 3 ]] || die "--ddsperf-seconds must be >= 3 (the first second is discarded)"

tool="$build/tests/dds_latency"
[[ -x "$tool" ]] || die "$tool not found: cmake --build $build --target dds_latency"
command -v ddsperf >/dev/null || { echo "dds_latency.sh: skipped: ddsperf not found (apt-get install cyclonedds-tools)" >&2; exit 77; }
[[ -z "$fastdds_xml" || -r "$fastdds_xml" ]] || die "cannot read --fastdds-xml $fastdds_xml"

# One Cyclone configuration for ddsperf and for our Cyclone backend; nothing of
# the caller's DDS environment leaks in.
export CYCLONEDDS_URI="file://$repo/deploy/dds/cyclonedds.xml"
unset CHASSIS_DDS CHASSIS_DDS_CONFIG CHASSIS_DDS_PARTITION CHASSIS_DDS_SECURITY FASTRTPS_DEFAULT_PROFILES_FILE
export CHASSIS_DEPLOY_DIR="$repo/deploy"

out=$(mktemp -d /tmp/dds_latency.XXXXXX)
failures=0
pids=()
cleanup() {
  local rc=$?
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  # A Fast DDS process killed on the SHM transport leaves its segments.
  if [[ ",$only," == *",fast-shm,"* || -n "$fastdds_xml" ]] && command -v fastdds >/dev/null; then
    fastdds shm clean >/dev/null 2>&1 || true
  fi
  if [[ -n "$keep" ]]; then mkdir -p "$keep" && cp -r "$out"/. "$keep"/; fi
  rm -rf "$out"
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

size=$("$tool" size)
ping_cpu=(); pong_cpu=(); ping_taskset=(); pong_taskset=()
if [[ $pin -eq 1 ]]; then
  ping_cpu=(--cpu 0); pong_cpu=(--cpu 1)
  ping_taskset=(taskset -c 0); pong_taskset=(taskset -c 1)
fi
# A run that takes longer than this is broken, not slow.
if [[ $rate_hz -gt 0 ]]; then
  run_timeout=$(( 30 + 2 * (samples + warmup) / rate_hz ))
  ours_rate=(--rate-hz "$rate_hz"); dp_rate=("${rate_hz}Hz")
else
  run_timeout=$(( 30 + (samples + warmup) / 1000 ))
  ours_rate=(); dp_rate=()
fi

# The Fast DDS variants, derived from the shipped profiles so that they
# differ from it in one respect each.
shipped_xml="$repo/deploy/dds/fastdds.xml"
python3 - "$shipped_xml" "$out/fastdds-shm.xml" "$out/fastdds-stock.xml" <<'PY'
import re, sys
src, shm_out, stock_out = sys.argv[1:]
xml = open(src).read()
def edit(text, pattern, repl, what):
    new, n = re.subn(pattern, repl, text, count=1, flags=re.S)
    if n != 1:
        sys.exit(f"dds_latency.sh: {src} no longer has {what}; update the variant edits")
    return new
shm = edit(xml, r"(</transport_descriptor>)",
           r"\1\n      <transport_descriptor><transport_id>chassis_shm</transport_id><type>SHM</type></transport_descriptor>",
           "a transport_descriptor")
shm = edit(shm, r"(<userTransports>)", r"\1\n          <transport_id>chassis_shm</transport_id>", "userTransports")
# A defaultUnicastLocatorList of UDP locators only would keep user data off SHM.
shm = edit(shm, r"\s*<defaultUnicastLocatorList>.*?</defaultUnicastLocatorList>", "", "a defaultUnicastLocatorList")
open(shm_out, "w").write(shm)
open(stock_out, "w").write(edit(xml, r"\s*<data_writer .*?</data_writer>", "", "a data_writer profile"))
PY

# vendor_env VENDOR XML -> env assignment for one of our processes
vendor_env() {
  if [[ $1 == fastdds && -n "$2" ]]; then echo "FASTRTPS_DEFAULT_PROFILES_FILE=$2"; fi
}

# DDS Security for the secured configurations: one keystore per protection
# level, with a ping and a pong identity allowed the benchmark's topics.
declare -A keystore_of
make_keystores() {
  local level ks
  for level in signed encrypted; do
    ks="$out/keystore-$level"
    "$build/bin/chassis-security" provision "$repo/deploy/sim.yaml" -o "$ks" --bin-dir "$build/bin" \
      --state "$level" --commands "$level" >/dev/null
    for who in ping pong; do
      "$build/bin/chassis-security" add "$ks" "$who@local" --publish 'bench/latency/*' --subscribe 'bench/latency/*' >/dev/null
    done
    keystore_of[$level]=$ks
  done
}
# security_env LEVEL WHO -> env assignment, or nothing for "none"
security_env() {
  if [[ $1 != none ]]; then echo "CHASSIS_DDS_SECURITY=${keystore_of[$1]}/local/$2@local"; fi
}

# run_ours LABEL DOMAIN PING_VENDOR PONG_VENDOR FILE [FASTDDS_XML] [SECURITY]
run_ours() {
  local label=$1 domain=$2 pingv=$3 pongv=$4 file=$5 xml=${6:-$fastdds_xml} sec=${7:-none}
  env CHASSIS_DDS_DOMAIN="$domain" $(vendor_env "$pongv" "$xml") $(security_env "$sec" pong) \
    timeout -k 2 $((run_timeout + 10)) "$tool" pong --vendor "$pongv" --qos "$qos" "${pong_cpu[@]}" \
    --timeout-ms $(((run_timeout + 5) * 1000)) >"$file.pong" 2>&1 &
  local pong=$!
  pids+=("$pong")
  if ! env CHASSIS_DDS_DOMAIN="$domain" $(vendor_env "$pingv" "$xml") $(security_env "$sec" ping) \
    timeout -k 2 "$run_timeout" "$tool" ping --vendor "$pingv" --qos "$qos" "${ping_cpu[@]}" \
    --samples "$samples" --warmup "$warmup" "${ours_rate[@]}" --timeout-ms $((run_timeout * 1000 - 2000)) >"$file" 2>&1; then
    echo "dds_latency.sh: $label failed:" >&2; cat "$file" "$file.pong" >&2
    failures=$((failures + 1))
  fi
  kill "$pong" 2>/dev/null || true
  wait "$pong" 2>/dev/null || true
}

run_ddsperf() {
  local domain=$1 file=$2
  timeout -k 2 $((dp_seconds + 15)) "${pong_taskset[@]}" ddsperf "${dp_qos[@]}" -i "$domain" -D $((dp_seconds + 5)) pong \
    >"$file.pong" 2>&1 &
  local pong=$!
  pids+=("$pong")
  timeout -k 2 $((dp_seconds + 10)) "${ping_taskset[@]}" ddsperf "${dp_qos[@]}" -i "$domain" -D "$dp_seconds" ping "${dp_rate[@]}" size "$size" \
    >"$file" 2>&1 || { echo "dds_latency.sh: ddsperf failed:" >&2; cat "$file" "$file.pong" >&2
                       failures=$((failures + 1)); }
  kill "$pong" 2>/dev/null || true
  wait "$pong" 2>/dev/null || true
}

# "p50 p90 p99 count" of one run's output, round-trip microseconds.
summarise() {
  local label=$1 file=$2
  if [[ $label == ddsperf ]]; then
    # Lines: "... size S mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N";
    # drop the first second (discovery, warm-up), median of the rest, x2.
    awk -v size="$size" '
      / size [0-9]+ mean / {
        for (i = 1; i <= NF; i++) {
          if ($i == "size" && $(i+1) != size) bad = 1
          if ($i == "50%") a[n] = $(i+1) + 0
          if ($i == "90%") b[n] = $(i+1) + 0
          if ($i == "99%") c[n] = $(i+1) + 0
          if ($i == "cnt") cnt += $(i+1)
        }
        n++
      }
      function med(x, k,   i, j, t, y) {
        for (i = 1; i < k; i++) y[i] = x[i]
        for (i = 1; i < k; i++) for (j = i + 1; j < k; j++) if (y[j] < y[i]) { t = y[i]; y[i] = y[j]; y[j] = t }
        return y[int(k / 2)]
      }
      END {
        if (bad || n < 2) { print "NA NA NA 0"; exit }
        printf "%.1f %.1f %.1f %d\n", 2 * med(a, n), 2 * med(b, n), 2 * med(c, n), cnt
      }' "$file"
  else
    awk '/^rtt_us / {
        for (i = 2; i <= NF; i++) { split($i, kv, "="); v[kv[1]] = kv[2] }
        printf "%.1f %.1f %.1f %d\n", v["p50"], v["p90"], v["p99"], v["count"]; found = 1
      }
      END { if (!found) print "NA NA NA 0" }' "$file"
  fi
}

configs=(ddsperf cyc-cyc fast-fast fast-cyc cyc-fast fast-shm fast-stock
         cyc-cyc-signed cyc-cyc-encrypted fast-fast-signed fast-fast-encrypted)
declare -A domain_of=([ddsperf]=210 [cyc-cyc]=211 [fast-fast]=212 [fast-cyc]=213 [cyc-fast]=214 [fast-shm]=215
                      [fast-stock]=216 [cyc-cyc-signed]=217 [cyc-cyc-encrypted]=218 [fast-fast-signed]=219
                      [fast-fast-encrypted]=220)
selected=()
for c in "${configs[@]}"; do [[ ",$only," == *",$c,"* ]] && selected+=("$c"); done
[[ ${#selected[@]} -gt 0 ]] || die "--only selects nothing from: ${configs[*]}"
if [[ ",$only," == *"-signed,"* || ",$only," == *"-encrypted,"* ]]; then
  [[ -x "$build/bin/chassis-security" ]] || die "$build/bin/chassis-security not found: cmake --build $build --target chassis-security"
  make_keystores
fi

echo "# dds_latency.sh: $(date -u +%Y-%m-%dT%H:%M:%SZ) nproc=$(nproc) kernel=$(uname -r) load=\"$(cut -d' ' -f1-3 /proc/loadavg)\""
echo "# payload $size bytes CDR (WheelState; ddsperf KS 'size $size'), rounds=$rounds samples=$samples warmup=$warmup" \
     "ddsperf=${dp_seconds}s listener rate_hz=$rate_hz pin=$pin qos=$qos fastdds_xml=${fastdds_xml:-deploy/dds/fastdds.xml}"
printf '%-20s %5s %9s %9s %9s %8s\n' config round p50_us p90_us p99_us count

declare -A p50s p90s p99s
for ((r = 1; r <= rounds; r++)); do
  for c in "${selected[@]}"; do
    f="$out/r$r-$c.txt"
    case $c in
      ddsperf) run_ddsperf "${domain_of[$c]}" "$f" ;;
      cyc-cyc) run_ours "$c" "${domain_of[$c]}" cyclonedds cyclonedds "$f" ;;
      fast-fast) run_ours "$c" "${domain_of[$c]}" fastdds fastdds "$f" ;;
      fast-cyc) run_ours "$c" "${domain_of[$c]}" fastdds cyclonedds "$f" ;;
      cyc-fast) run_ours "$c" "${domain_of[$c]}" cyclonedds fastdds "$f" ;;
      fast-shm) run_ours "$c" "${domain_of[$c]}" fastdds fastdds "$f" "$out/fastdds-shm.xml" ;;
      fast-stock) run_ours "$c" "${domain_of[$c]}" fastdds fastdds "$f" "$out/fastdds-stock.xml" ;;
      cyc-cyc-*) run_ours "$c" "${domain_of[$c]}" cyclonedds cyclonedds "$f" "" "${c##*-}" ;;
      fast-fast-*) run_ours "$c" "${domain_of[$c]}" fastdds fastdds "$f" "" "${c##*-}" ;;
    esac
    read -r a b d n < <(summarise "$c" "$f")
    if [[ $a == NA ]]; then
      echo "dds_latency.sh: $c round $r produced no figures:" >&2; cat "$f" >&2
      failures=$((failures + 1))
    fi
    printf '%-20s %5d %9s %9s %9s %8s\n' "$c" "$r" "$a" "$b" "$d" "$n"
    p50s[$c]+="$a "; p90s[$c]+="$b "; p99s[$c]+="$d "
  done
done

median() { tr ' ' '\n' | grep -v '^$' | grep -v NA | sort -g | awk '{ x[NR] = $1 } END { if (NR == 0) print "NA"; else print x[int((NR + 1) / 2)] }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "NA" || b == "NA" || b == 0) print "NA"; else printf "%.2f", a / b }'; }

echo
echo "# median over rounds; ratio = p50 / ddsperf p50 (ping -> pong); vs_twin = p50 / the same vendors' unsecured p50"
printf '%-20s %9s %9s %9s %8s %8s\n' config p50_us p90_us p99_us ratio vs_twin
ref=NA
[[ -n "${p50s[ddsperf]:-}" ]] && ref=$(echo "${p50s[ddsperf]}" | median)
for c in "${selected[@]}"; do
  m50=$(echo "${p50s[$c]}" | median)
  twin=NA
  case $c in
    *-signed|*-encrypted) t=${c%-*}; [[ -n "${p50s[$t]:-}" ]] && twin=$(ratio "$m50" "$(echo "${p50s[$t]}" | median)") ;;
  esac
  printf '%-20s %9s %9s %9s %8s %8s\n' "$c" "$m50" "$(echo "${p90s[$c]}" | median)" "$(echo "${p99s[$c]}" | median)" \
    "$(ratio "$m50" "$ref")" "$twin"
done
[[ $failures -eq 0 ]] || { echo "dds_latency.sh: $failures run(s) failed" >&2; exit 1; }
