#!/usr/bin/env bash
# Runs a command inside a throw-away virtual machine whose kernel has what this
# machine's lacks (SocketCAN, vcan/vxcan, uinput, evdev), with the host's own
# file system and binaries: Debian's stock kernel under qemu (software
# emulation, no KVM needed), a busybox initramfs, the host's / shared
# read-only over 9p and chosen folders (the build tree) read-write at the same
# paths, and the command run in a chroot of it. tests/vm/README.md says how
# it works and what it had to get right.
#
#   tests/vm/run-in-vm.sh [options] -- COMMAND [ARGS...]
#
#   --rw DIR         share DIR read-write at the same path (repeatable)
#   --modules LIST   kernel modules to load, comma separated (e.g. vcan,can-raw,uinput)
#   --env NAME=VAL   set in the guest's environment (repeatable); the guest
#                    otherwise starts with PATH, HOME=/tmp and the working
#                    folder of the caller
#   --timeout S      wall-clock limit for the whole VM (default 900)
#   --mem MB         guest memory (default 1536)
#   --smp N          guest CPUs (default: 2 if the host has 2 or more)
#   --cache DIR      kernel and initramfs cache (default $CHASSIS_VM_CACHE,
#                    else ${XDG_CACHE_HOME:-~/.cache}/chassis-vm)
#   --log FILE       also keep the guest console in FILE
#   --fetch-only     download and unpack the kernel, build the initramfs, exit
#
# Prints the guest console, then one line "run-in-vm: PASS" or
# "run-in-vm: FAIL (...)". Exit status: the command's own (0 = pass), or 125
# when the VM itself could not be set up or did not report back (timeout,
# kernel panic).
#
# The kernel is the one Debian's `linux-image-amd64` depends on today, resolved
# with apt-cache on every run (old kernel packages leave the archive, so the
# version is never written down here), fetched with `apt-get download` and
# unpacked into the cache — never installed. Only vmlinuz and the module
# folders below are kept (about 16 MB of 400).
set -euo pipefail

die() {
  echo "run-in-vm: $*" >&2
  echo "run-in-vm: FAIL (set-up: $*)"
  exit 125
}

rw_dirs=()
modules=""
guest_env=()
timeout_s=900
mem_mb=1536
smp=$(($(nproc) >= 2 ? 2 : 1))
cache="${CHASSIS_VM_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/chassis-vm}"
log=""
fetch_only=0
while (($#)); do
  case "$1" in
    --rw) rw_dirs+=("$(realpath "$2")"); shift 2 ;;
    --modules) modules="$2"; shift 2 ;;
    --env) guest_env+=("$2"); shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --mem) mem_mb="$2"; shift 2 ;;
    --smp) smp="$2"; shift 2 ;;
    --cache) cache="$2"; shift 2 ;;
    --log) log="$2"; shift 2 ;;
    --fetch-only) fetch_only=1; shift ;;
    --) shift; break ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) die "unknown option '$1' (see --help)" ;;
  esac
done
((fetch_only)) || (($#)) || die "no command given (usage: run-in-vm.sh [options] -- COMMAND [ARGS...])"

for tool in qemu-system-x86_64 busybox cpio apt-cache apt-get dpkg-deb timeout; do
  command -v "$tool" >/dev/null || die "'$tool' is missing (tools/setup-debian.sh installs qemu-system-x86 busybox-static cpio xz-utils)"
done
busybox_bin=$(command -v busybox)
# The initramfs runs before any library is there: busybox must be the static one.
ldd_out=$(LC_ALL=C ldd "$busybox_bin" 2>&1 || true)
if [[ "$ldd_out" != *"not a dynamic executable"* ]]; then
  die "$busybox_bin is dynamically linked; install busybox-static"
fi

# ---- the kernel: resolve, fetch, unpack the subset we need ------------------
kpkg=$(apt-cache depends linux-image-amd64 2>/dev/null | sed -n 's/^ *Depends: \(linux-image-[0-9][^ ]*\)$/\1/p' | head -n1)
[[ -n "$kpkg" ]] || die "apt-cache cannot resolve linux-image-amd64 (run apt-get update?)"
kdir="$cache/$kpkg"
# kernel/net/sched: queueing disciplines (tc), to make a transmit queue fill up.
module_folders=(kernel/net/can kernel/drivers/net/can kernel/drivers/input kernel/drivers/virtio
                kernel/net/9p kernel/fs/9p kernel/fs/netfs kernel/fs/fscache kernel/net/sched)
subset_id=$(printf '%s\n' "${module_folders[@]}" | sha256sum | cut -c1-12)
if [[ ! -f "$kdir/.complete" || "$(cat "$kdir/.subset" 2>/dev/null)" != "$subset_id" ]]; then
  echo "run-in-vm: fetching $kpkg (about 70 MB, once; cached in $kdir)" >&2
  mkdir -p "$cache"
  tmp=$(mktemp -d "$cache/.fetch.XXXXXX")
  trap 'rm -rf "$tmp"' EXIT
  # apt-get download runs as the _apt user when root; it must be able to write here.
  chmod 777 "$tmp"
  (cd "$tmp" && apt-get download -q "$kpkg" >&2) || die "apt-get download $kpkg failed"
  deb=$(ls "$tmp"/*.deb)
  patterns=('./boot/vmlinuz-*')
  for f in "${module_folders[@]}"; do patterns+=("./lib/modules/*/$f/*"); done
  mkdir -p "$tmp/root"
  dpkg-deb --fsys-tarfile "$deb" | tar -x -C "$tmp/root" --wildcards "${patterns[@]}" \
    || die "cannot unpack $deb"
  kver=$(ls "$tmp/root/lib/modules")
  # The .deb has no modules.dep (its postinst makes one) and this machine has
  # no kmod: busybox builds it.
  "$busybox_bin" depmod -b "$tmp/root" "$kver" || die "busybox depmod failed"
  rm -rf "$kdir"
  mv "$tmp/root" "$kdir"
  echo "$kver" > "$kdir/.complete"
  echo "$subset_id" > "$kdir/.subset"
  rm -rf "$tmp"
  trap - EXIT
fi
kver=$(cat "$kdir/.complete")
vmlinuz="$kdir/boot/vmlinuz-$kver"
[[ -f "$vmlinuz" ]] || die "$vmlinuz missing; remove $kdir to fetch again"

# ---- the initramfs: busybox, the modules, /init -----------------------------
# Generic: what to run comes on the kernel command line, so one image serves
# every run and is rebuilt only when this script or the kernel changes.
read -r -d '' init_script <<'INIT' || true
#!/bin/busybox sh
/bin/busybox --install -s /bin
ln -s /bin/busybox /sbin/modprobe 2>/dev/null
export PATH=/bin:/sbin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
arg() { sed -n "s/.*chassis\.$1=\([^ ]*\).*/\1/p" /proc/cmdline; }
report() { echo "run-in-vm: $1"; poweroff -f; }
for m in virtio_pci 9pnet_virtio 9p $(arg modules | tr , ' '); do
  modprobe "$m" || report "FAIL (guest: modprobe $m failed)"
done
opts=trans=virtio,version=9p2000.L,msize=512000,cache=none
mkdir -p /host
mount -t 9p -o "$opts,ro" hostroot /host || report "FAIL (guest: cannot mount the host's / over 9p)"
mount -t proc proc /host/proc
mount -t sysfs sys /host/sys
mount -t devtmpfs dev /host/dev
mkdir -p /host/dev/pts /host/dev/shm 2>/dev/null
mount -t devpts devpts /host/dev/pts
mount -t tmpfs tmp /host/dev/shm
mount -t tmpfs tmp /host/tmp
mount -t tmpfs run /host/run
# After the tmpfs mounts, so that a shared folder below /tmp stays visible;
# the read-only ones first, so that a read-write one inside them shows.
i=0
for d in $(arg ro | tr , ' '); do
  mkdir -p "/host$d" 2>/dev/null
  mount -t 9p -o "$opts,ro" "ro$i" "/host$d" || report "FAIL (guest: cannot mount $d read-only)"
  i=$((i + 1))
done
i=0
for d in $(arg rw | tr , ' '); do
  mkdir -p "/host$d" 2>/dev/null
  mount -t 9p -o "$opts" "rw$i" "/host$d" || report "FAIL (guest: cannot mount $d read-write)"
  i=$((i + 1))
done
ip link set lo up
job=$(arg job)
chroot /host /bin/sh "$job"
rc=$?
[ "$rc" = 0 ] && report PASS
report "FAIL (exit status $rc)"
INIT

initrd="$kdir/initramfs.cpio.gz"
stamp=$( { printf "%s\n" "$init_script" "$kver" "$subset_id"; sha256sum "$busybox_bin"; } | sha256sum | cut -c1-16)
if [[ ! -f "$initrd" || "$(cat "$kdir/initramfs.stamp" 2>/dev/null)" != "$stamp" ]]; then
  ird=$(mktemp -d "$cache/.initrd.XXXXXX")
  mkdir -p "$ird"/{bin,sbin,proc,sys,dev,host,lib/modules}
  cp "$busybox_bin" "$ird/bin/busybox"
  cp -a "$kdir/lib/modules/$kver" "$ird/lib/modules/"
  printf '%s\n' "$init_script" > "$ird/init"
  chmod +x "$ird/init"
  (cd "$ird" && find . | cpio -o -H newc --quiet | gzip -1) > "$initrd.tmp"
  mv "$initrd.tmp" "$initrd"
  echo "$stamp" > "$kdir/initramfs.stamp"
  rm -rf "$ird"
fi
((fetch_only)) && { echo "run-in-vm: kernel $kver and initramfs ready in $kdir"; exit 0; }

# ---- the job: environment, working folder, command --------------------------
jobs_dir="$cache/jobs"
mkdir -p "$jobs_dir"
job_dir=$(mktemp -d "$jobs_dir/job.XXXXXX")
console=$(mktemp "$jobs_dir/console.XXXXXX")
cleanup() { rm -rf "$job_dir" "$console"; }
trap cleanup EXIT
{
  echo "export PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/tmp LANG=C.UTF-8"
  for kv in "${guest_env[@]}"; do printf 'export %q\n' "$kv"; done
  printf 'cd %q || exit 125\n' "$PWD"
  printf '%q ' "$@"
  echo
} > "$job_dir/job.sh"
rw_dirs+=("$job_dir")

# The guest mounts fresh tmpfs on /tmp, /run and /dev/shm: a checkout or a
# working folder below them (a clone in /tmp, say) is shared read-only on top,
# unless a read-write share already covers it.
ro_dirs=()
for d in "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd -P)" "$(pwd -P)"; do
  case "$d" in /tmp/* | /run/* | /dev/shm/*) ;; *) continue ;; esac
  covered=0
  for r in "${rw_dirs[@]}" "${ro_dirs[@]}"; do
    [[ "$d" == "$r" || "$d" == "$r"/* ]] && covered=1
  done
  ((covered)) || ro_dirs+=("$d")
done

virtfs=(-virtfs "local,path=/,mount_tag=hostroot,security_model=none,readonly=on,multidevs=remap")
ro_arg=""
for i in "${!ro_dirs[@]}"; do
  d="${ro_dirs[$i]}"
  [[ "$d" != *[,\ ]* ]] || die "a shared folder may not contain ',' or spaces: $d"
  virtfs+=(-virtfs "local,path=$d,mount_tag=ro$i,security_model=none,readonly=on,multidevs=remap")
  ro_arg+="${ro_arg:+,}$d"
done
rw_arg=""
for i in "${!rw_dirs[@]}"; do
  d="${rw_dirs[$i]}"
  [[ "$d" != *[,\ ]* ]] || die "a shared folder may not contain ',' or spaces: $d"
  virtfs+=(-virtfs "local,path=$d,mount_tag=rw$i,security_model=none,multidevs=remap")
  rw_arg+="${rw_arg:+,}$d"
done

# TCG: -cpu max has AVX2 but no AVX-512, so the binaries run here must not be
# built with -march=native on a host that has it.
append="console=ttyS0 panic=-1 quiet loglevel=3 chassis.job=$job_dir/job.sh chassis.ro=$ro_arg chassis.rw=$rw_arg chassis.modules=$modules"
set +e
timeout --kill-after=10 "$timeout_s" qemu-system-x86_64 -m "$mem_mb" -smp "$smp" -cpu max -accel tcg,thread=multi \
  -nodefaults -no-user-config -display none -serial stdio -no-reboot \
  -kernel "$vmlinuz" -initrd "$initrd" -append "$append" "${virtfs[@]}" </dev/null 2>&1 \
  | stdbuf -o0 tr -d '\r' | tee "$console"
qemu_rc=${PIPESTATUS[0]}
set -e
[[ -n "$log" ]] && cp "$console" "$log"

result=$(grep -a '^run-in-vm: \(PASS\|FAIL\)' "$console" | tail -n1 || true)
if [[ "$result" == "run-in-vm: PASS" ]]; then
  exit 0
elif [[ "$result" =~ ^run-in-vm:\ FAIL\ \(exit\ status\ ([0-9]+)\)$ ]]; then
  exit "${BASH_REMATCH[1]}"
elif [[ -n "$result" ]]; then
  exit 125
fi
if ((qemu_rc == 124 || qemu_rc == 137)); then
  echo "run-in-vm: FAIL (the VM did not finish within ${timeout_s} s)"
else
  echo "run-in-vm: FAIL (the VM stopped without reporting a result; qemu exit status $qemu_rc)"
fi
exit 125
