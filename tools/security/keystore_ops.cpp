#include "keystore_ops.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "chassis/config/config.hpp"
#include "chassis/service/endpoints.hpp"
#include "keystore.hpp"

namespace chassis::security {
namespace fs = std::filesystem;
namespace {

using namespace std::chrono_literals;

// Certificates start an hour back: a host whose clock lags the provisioning
// computer's by less than that still accepts them.
constexpr auto kBackdate = 1h;

// What a keystore remembers between runs (KEYSTORE/keystore.conf): the
// deployment it is for and how its documents are written.
struct Settings {
  std::string deployment;
  Domains domains;
  std::string partition = "*";
  Protection protection;
};

fs::path settings_file(const fs::path& ks) { return ks / "keystore.conf"; }
fs::path ca_dir(const fs::path& ks) { return ks / "ca"; }
fs::path index_file(const fs::path& ks) { return ca_dir(ks) / "index.tsv"; }

Level parse_level(const std::string& s, const fs::path& file) {
  if (s == "signed") return Level::Signed;
  if (s == "encrypted") return Level::Encrypted;
  throw std::runtime_error(file.string() + ": protection '" + s + "': expected signed or encrypted");
}

void save(const fs::path& ks, const Settings& s) {
  std::ostringstream o;
  o << "# Written by chassis-security; what its documents are made from.\n"
    << "deployment=" << s.deployment << "\n"
    << "domain_min=" << s.domains.min << "\n"
    << "domain_max=" << s.domains.max << "\n"
    << "partition=" << s.partition << "\n"
    << "commands=" << to_string(s.protection.commands) << "\n"
    << "state=" << to_string(s.protection.state) << "\n";
  write_file(settings_file(ks), o.str());
}

Settings load(const fs::path& ks) {
  const fs::path file = settings_file(ks);
  if (!fs::exists(file)) {
    throw std::runtime_error(ks.string() + " is not a keystore (no keystore.conf): make one with chassis-security provision");
  }
  Settings s;
  std::istringstream in(read_text(file));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) throw std::runtime_error(file.string() + ": unreadable line '" + line + "'");
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "deployment") s.deployment = v;
    else if (k == "domain_min") s.domains.min = static_cast<std::uint32_t>(std::stoul(v));
    else if (k == "domain_max") s.domains.max = static_cast<std::uint32_t>(std::stoul(v));
    else if (k == "partition") s.partition = v;
    else if (k == "commands") s.protection.commands = parse_level(v, file);
    else if (k == "state") s.protection.state = parse_level(v, file);
  }
  return s;
}

// One line of ca/index.tsv per certificate ever issued.
struct Issued {
  std::string serial;
  std::string name;
  std::string host;
  std::int64_t not_after = 0;   // Unix time
  std::int64_t revoked_at = 0;  // Unix time, 0 = not revoked
};

std::vector<Issued> load_index(const fs::path& ks) {
  std::vector<Issued> out;
  if (!fs::exists(index_file(ks))) return out;
  std::istringstream in(read_text(index_file(ks)));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream f(line);
    Issued i;
    f >> i.serial >> i.name >> i.host >> i.not_after >> i.revoked_at;
    if (!f) throw std::runtime_error(index_file(ks).string() + ": unreadable line '" + line + "'");
    out.push_back(i);
  }
  return out;
}

void save_index(const fs::path& ks, const std::vector<Issued>& index) {
  std::ostringstream o;
  o << "# serial\tidentity\thost\tnot_after (Unix s)\trevoked_at (Unix s, 0 = valid)\n";
  for (const auto& i : index) {
    o << i.serial << '\t' << i.name << '\t' << i.host << '\t' << i.not_after << '\t' << i.revoked_at << '\n';
  }
  write_file(index_file(ks), o.str(), 0600);
}

std::int64_t unix_s(Clock::time_point t) { return std::chrono::duration_cast<std::chrono::seconds>(t.time_since_epoch()).count(); }
Clock::time_point from_unix(std::int64_t s) { return Clock::time_point(std::chrono::seconds(s)); }

void make_dir(const fs::path& p, unsigned mode) {
  fs::create_directories(p);
  if (chmod(p.c_str(), mode) != 0) throw std::runtime_error(p.string() + ": cannot set its mode");
}

// Writes `data` unless the file already holds exactly that: files that did
// not change keep their dates, so a copy to the hosts shows what did.
bool update(const fs::path& file, const std::string& data, unsigned mode = 0644) {
  if (fs::exists(file) && read_text(file) == data) return false;
  write_file(file, data, mode);
  return true;
}

struct Ca {
  Key key;
  Cert cert;
};

Ca load_ca(const fs::path& ks) {
  const fs::path dir = ca_dir(ks);
  if (!fs::exists(dir / "ca.key")) {
    throw std::runtime_error(ks.string() + ": no CA key (ca/ca.key): the CA stays on the computer that provisioned "
                                           "the keystore; run this there");
  }
  return {read_key(dir / "ca.key"), read_cert(dir / "ca.pem")};
}

// The identity directories of the keystore: host/name.
std::vector<std::pair<std::string, std::string>> identity_dirs(const fs::path& ks) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& h : fs::directory_iterator(ks)) {
    if (!h.is_directory() || h.path().filename() == "ca") continue;
    for (const auto& i : fs::directory_iterator(h.path())) {
      if (i.is_directory() && fs::exists(i.path() / "cert.pem")) {
        out.emplace_back(h.path().filename().string(), i.path().filename().string());
      }
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string find_host(const fs::path& ks, const std::string& name) {
  for (const auto& [host, n] : identity_dirs(ks)) {
    if (n == name) return host;
  }
  throw std::runtime_error(ks.string() + ": no identity '" + name + "' (chassis-security list shows them)");
}

std::string crl_of(const fs::path& ks, const Ca& ca, const std::vector<Issued>& index) {
  std::vector<Revoked> revoked;
  for (const auto& i : index) {
    if (i.revoked_at != 0) revoked.push_back({i.serial, from_unix(i.revoked_at)});
  }
  (void)ks;
  return make_crl(ca.cert, ca.key, revoked);
}

// The public files every identity directory carries: the CA, governance,
// revocation list, every identity's certificate. Returns how many changed.
int distribute(const fs::path& ks, const std::string& ca_pem, const std::string& governance,
               const std::string& crl, const std::string& peers) {
  int changed = 0;
  for (const auto& [host, name] : identity_dirs(ks)) {
    const fs::path dir = ks / host / name;
    changed += update(dir / "ca.pem", ca_pem);
    changed += update(dir / "governance.p7s", governance);
    changed += update(dir / "crl.pem", crl);
    changed += update(dir / "peers.pem", peers);
  }
  return changed;
}

std::string peers_of(const fs::path& ks) {
  std::string out;
  for (const auto& [host, name] : identity_dirs(ks)) out += read_text(ks / host / name / "cert.pem");
  return out;
}

Validity validity_for(int days) {
  const auto now = Clock::now();
  return {now - kBackdate, now + std::chrono::hours(24) * days};
}

struct Endpoints {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  std::vector<std::string> deny_publish;
};

void add_unique(std::vector<std::string>& v, std::string s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(std::move(s));
}

// A replayer publishes what its configuration (and command line) says it
// replays: `topics` (every topic if none), minus `exclude`, remapped.
void replayed_topics(const launcher::ServiceSpec& s, Endpoints& e) {
  std::vector<std::string> include, exclude;
  std::map<std::string, std::string> remap;
  if (s.config) {
    const auto cfg = config::Node::load_file(*s.config);
    include = cfg.get_or<std::vector<std::string>>("topics", {});
    exclude = cfg.get_or<std::vector<std::string>>("exclude", {});
    if (auto m = cfg.child("remap")) {
      for (const auto& [from, to] : m->entries()) remap[from] = to.as<std::string>();
    }
  }
  auto split = [](const std::string& list) {
    std::vector<std::string> out;
    std::stringstream ss(list);
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (!item.empty()) out.push_back(item);
    }
    return out;
  };
  for (std::size_t i = 0; i + 1 < s.args.size(); ++i) {
    if (s.args[i] == "--topics") include = split(s.args[i + 1]);
    if (s.args[i] == "--exclude") exclude = split(s.args[i + 1]);
    if (s.args[i] == "--remap") {
      for (const auto& r : split(s.args[i + 1])) {
        const auto sep = r.find(":=");
        if (sep != std::string::npos) remap[r.substr(0, sep)] = r.substr(sep + 2);
      }
    }
  }
  if (include.empty()) include.push_back("*");
  for (auto& t : include) add_unique(e.publish, t);
  for (auto& t : exclude) add_unique(e.deny_publish, t);
  for (const auto& [from, to] : remap) {
    add_unique(e.publish, to);
    add_unique(e.deny_publish, from);  // published under its new name only
  }
}

Endpoints endpoints_of(const launcher::Identity& id) {
  const auto* row = endpoints::find(id.role);
  Endpoints e;
  for (auto t : row->writes) add_unique(e.publish, std::string(t));
  for (auto t : row->reads) add_unique(e.subscribe, std::string(t));
  if (row->reads_everything) add_unique(e.subscribe, "*");
  if (row->writes_recorded_topics && id.service != nullptr) replayed_topics(*id.service, e);
  for (const auto& c : row->writes_if_configured) {
    if (id.service == nullptr || !id.service->config) continue;
    if (config::Node::load_file(*id.service->config).get_or<bool>(std::string(c.key), false)) {
      for (auto t : c.writes) add_unique(e.publish, std::string(t));
    }
  }
  return e;
}

// An identity's endpoints, also in a plain list beside its permissions
// (grant.txt): what a re-issue grants again.
void save_grant(const fs::path& dir, const Endpoints& e) {
  std::ostringstream o;
  for (const auto& t : e.publish) o << "publish " << t << "\n";
  for (const auto& t : e.subscribe) o << "subscribe " << t << "\n";
  for (const auto& t : e.deny_publish) o << "deny-publish " << t << "\n";
  update(dir / "grant.txt", o.str());
}

Endpoints load_grant(const fs::path& dir) {
  Endpoints e;
  std::istringstream in(read_text(dir / "grant.txt"));
  std::string kind, topic;
  while (in >> kind >> topic) {
    if (kind == "publish") e.publish.push_back(topic);
    else if (kind == "subscribe") e.subscribe.push_back(topic);
    else if (kind == "deny-publish") e.deny_publish.push_back(topic);
    else throw std::runtime_error((dir / "grant.txt").string() + ": unknown line '" + kind + " " + topic + "'");
  }
  return e;
}

// Signs and writes the identity's permissions; false when they were already so.
bool write_permissions(const fs::path& dir, const std::string& name, const Cert& cert, const Endpoints& e,
                       const Settings& s, const Ca& ca) {
  Grant g;
  g.name = name;
  g.subject = subject_text(cert);
  g.validity = {not_before(cert), not_after(cert)};
  g.publish = e.publish;
  g.subscribe = e.subscribe;
  g.deny_publish = e.deny_publish;
  g.partition = s.partition;
  const std::string xml = permissions_xml(g, s.domains);
  save_grant(dir, e);
  if (fs::exists(dir / "permissions.xml") && fs::exists(dir / "permissions.p7s") &&
      read_text(dir / "permissions.xml") == xml) {
    return false;
  }
  write_file(dir / "permissions.xml", xml);
  write_file(dir / "permissions.p7s", sign_document(xml, ca.cert, ca.key));
  return true;
}

// A new key and certificate in `dir`, recorded in the index.
Cert issue_identity(const fs::path& dir, const std::string& name, const std::string& host, int days,
                    const Settings& s, const Ca& ca, std::vector<Issued>& index) {
  make_dir(dir, 0700);
  Key key = generate_key();
  std::string serial;
  Cert cert = issue(key, {name, s.deployment}, validity_for(days), ca.cert, ca.key, &serial);
  write_file(dir / "key.pem", to_pem(key), 0600);
  write_file(dir / "cert.pem", to_pem(cert));
  index.push_back({serial, name, host, unix_s(not_after(cert)), 0});
  return cert;
}

bool revoked(const std::vector<Issued>& index, const std::string& serial) {
  return std::any_of(index.begin(), index.end(), [&](const Issued& i) { return i.serial == serial && i.revoked_at != 0; });
}

// Whether the identity in `dir` can stay as it is.
bool usable(const fs::path& dir, const std::vector<Issued>& index, std::string* why) {
  if (!fs::exists(dir / "cert.pem") || !fs::exists(dir / "key.pem")) {
    *why = "new";
    return false;
  }
  const Cert c = read_cert(dir / "cert.pem");
  if (not_after(c) < Clock::now() + std::chrono::hours(24)) {
    *why = "expired or expiring within a day";
    return false;
  }
  if (revoked(index, serial_hex(c))) {
    *why = "revoked";
    return false;
  }
  return true;
}

void finish(const fs::path& ks, const Settings& s, const Ca& ca, const std::vector<Issued>& index, std::ostream& log) {
  const std::string governance_text = governance_xml(s.domains, s.protection);
  std::string governance_signed;
  if (fs::exists(ks / "governance.xml") && fs::exists(ks / "governance.p7s") &&
      read_text(ks / "governance.xml") == governance_text) {
    governance_signed = read_text(ks / "governance.p7s");
  } else {
    write_file(ks / "governance.xml", governance_text);
    governance_signed = sign_document(governance_text, ca.cert, ca.key);
    write_file(ks / "governance.p7s", governance_signed);
    log << "signed governance.xml\n";
  }
  save_index(ks, index);
  const int changed = distribute(ks, to_pem(ca.cert), governance_signed, crl_of(ks, ca, index), peers_of(ks));
  if (changed > 0) log << "updated " << changed << " shared file(s) (CA, governance, revocation list, peers)\n";
}

}  // namespace

void provision(const launcher::Deployment& d, const ProvisionOptions& o, std::ostream& log) {
  const fs::path ks = fs::absolute(o.keystore);
  const auto ids = launcher::identities(d);
  Settings s;
  s.deployment = d.name;
  if (d.dds.domain) s.domains = {*d.dds.domain, *d.dds.domain};
  if (d.dds.partition) s.partition = *d.dds.partition;
  s.protection = o.protection;
  for (const auto& h : d.hosts) {
    if (h.name == "ca") throw std::runtime_error("host 'ca': the name is the keystore's CA directory; rename the host");
    // Per-host or per-service domains would each need their grants: one
    // domain for the whole deployment, or any.
    if (h.dds.domain && (!d.dds.domain || *h.dds.domain != *d.dds.domain)) s.domains = {};
  }
  for (const auto& sv : d.services) {
    if (sv.dds.domain && (!d.dds.domain || *sv.dds.domain != *d.dds.domain)) s.domains = {};
    if (sv.dds.partition && sv.dds.partition != d.dds.partition) s.partition = "*";
  }

  make_dir(ks, 0755);
  Ca ca;
  if (!fs::exists(ca_dir(ks) / "ca.key")) {
    make_dir(ca_dir(ks), 0700);
    ca.key = generate_key();
    const auto now = Clock::now();
    ca.cert = make_ca(ca.key, {d.name + " CA", d.name}, {now - kBackdate, now + std::chrono::hours(24) * o.ca_days});
    write_file(ca_dir(ks) / "ca.key", to_pem(ca.key), 0600);
    write_file(ca_dir(ks) / "ca.pem", to_pem(ca.cert));
    log << "created the CA of '" << d.name << "' (ECDSA P-256, until " << human_date(not_after(ca.cert)) << ")\n";
  } else {
    const Settings old = load(ks);
    if (old.deployment != d.name) {
      throw std::runtime_error(ks.string() + " is the keystore of deployment '" + old.deployment + "', not of '" +
                               d.name + "'");
    }
    ca = load_ca(ks);
  }
  save(ks, s);

  std::vector<Issued> index = load_index(ks);
  int issued = 0, kept = 0, permissions = 0;
  std::set<std::string> wanted;
  for (const auto& id : ids) {
    wanted.insert(id.host + "/" + id.name);
    const fs::path dir = launcher::identity_dir(ks, id.host, id.name);
    std::string why;
    Cert cert;
    if (usable(dir, index, &why)) {
      cert = read_cert(dir / "cert.pem");
      ++kept;
    } else {
      cert = issue_identity(dir, id.name, id.host, o.identity_days, s, ca, index);
      log << "issued " << id.name << " (" << why << ", until " << human_date(not_after(cert)) << ")\n";
      ++issued;
    }
    permissions += write_permissions(dir, id.name, cert, endpoints_of(id), s, ca);
  }
  for (const auto& [host, name] : identity_dirs(ks)) {
    if (!wanted.contains(host + "/" + name)) {
      log << "note: " << name << " is in the keystore but not in the deployment (revoke it: chassis-security revoke "
          << ks.string() << " " << name << ")\n";
    }
  }
  finish(ks, s, ca, index, log);
  log << ks.string() << ": " << ids.size() << " identities (" << issued << " issued, " << kept << " kept), "
      << permissions << " permissions signed\n";
  for (const auto& h : d.hosts) log << "  copy " << (ks / h.name).string() << "/ to host " << h.name << "\n";
}

void reissue(const fs::path& keystore, const std::string& name, int days, bool revoke_old, std::ostream& log) {
  const fs::path ks = fs::absolute(keystore);
  const Settings s = load(ks);
  const Ca ca = load_ca(ks);
  const std::string host = find_host(ks, name);
  const fs::path dir = ks / host / name;
  std::vector<Issued> index = load_index(ks);
  const Cert old = read_cert(dir / "cert.pem");
  const std::string old_serial = serial_hex(old);
  // The same endpoints as before.
  const Endpoints e = load_grant(dir);
  const Cert cert = issue_identity(dir, name, host, days, s, ca, index);
  fs::remove(dir / "permissions.xml");
  write_permissions(dir, name, cert, e, s, ca);
  log << "re-issued " << name << " (serial " << serial_hex(cert) << ", until " << human_date(not_after(cert))
      << "): copy " << dir.string() << "/ to host " << host << "\n";
  if (revoke_old) {
    for (auto& i : index) {
      if (i.serial == old_serial) i.revoked_at = unix_s(Clock::now());
    }
    log << "revoked its old certificate " << old_serial << ": copy every host its share again (crl.pem changed)\n";
  }
  save_index(ks, index);
  if (revoke_old) {
    const std::string governance = read_text(ks / "governance.p7s");
    distribute(ks, to_pem(ca.cert), governance, crl_of(ks, ca, index), peers_of(ks));
  } else {
    update(dir / "peers.pem", peers_of(ks));
  }
}

void revoke(const fs::path& keystore, const std::string& name, std::ostream& log) {
  const fs::path ks = fs::absolute(keystore);
  (void)load(ks);
  const Ca ca = load_ca(ks);
  const std::string host = find_host(ks, name);
  const fs::path dir = ks / host / name;
  std::vector<Issued> index = load_index(ks);
  const std::string serial = serial_hex(read_cert(dir / "cert.pem"));
  bool found = false;
  for (auto& i : index) {
    if (i.serial == serial) {
      i.revoked_at = unix_s(Clock::now());
      found = true;
    }
  }
  if (!found) index.push_back({serial, name, host, 0, unix_s(Clock::now())});
  save_index(ks, index);
  fs::remove_all(dir);
  const std::string governance = read_text(ks / "governance.p7s");
  distribute(ks, to_pem(ca.cert), governance, crl_of(ks, ca, index), peers_of(ks));
  log << "revoked " << name << " (serial " << serial << ") and deleted its key from the keystore\n"
      << "copy every host its share again: each identity's crl.pem now lists it, and a host without the new one "
         "still admits it\n";
}

void add(const fs::path& keystore, const std::string& name, const std::vector<std::string>& publish,
         const std::vector<std::string>& subscribe, int days, std::ostream& log) {
  const fs::path ks = fs::absolute(keystore);
  const auto at = name.find('@');
  if (at == std::string::npos || at == 0 || at + 1 == name.size() || name.size() > 31) {
    throw std::runtime_error("identity '" + name + "': expected <who>@<host>, at most 31 characters");
  }
  const std::string host = name.substr(at + 1);
  const Settings s = load(ks);
  const Ca ca = load_ca(ks);
  const fs::path dir = launcher::identity_dir(ks, host, name);
  if (fs::exists(dir / "cert.pem")) throw std::runtime_error(dir.string() + " exists: re-issue or revoke it instead");
  std::vector<Issued> index = load_index(ks);
  const Cert cert = issue_identity(dir, name, host, days, s, ca, index);
  Endpoints e;
  e.publish = publish;
  e.subscribe = subscribe;
  write_permissions(dir, name, cert, e, s, ca);
  finish(ks, s, ca, index, log);
  log << "added " << name << " (until " << human_date(not_after(cert)) << "): " << dir.string() << "\n";
}

void list(const fs::path& keystore, std::ostream& out) {
  const fs::path ks = fs::absolute(keystore);
  const Settings s = load(ks);
  const Cert ca = read_cert(ks / "ca" / "ca.pem");
  out << "keystore of '" << s.deployment << "', CA until " << human_date(not_after(ca)) << ", domains " << s.domains.min
      << ".." << s.domains.max << ", partition '" << s.partition << "', commands " << to_string(s.protection.commands)
      << ", state " << to_string(s.protection.state) << "\n";
  const auto index = load_index(ks);
  const auto now = Clock::now();
  for (const auto& [host, name] : identity_dirs(ks)) {
    const Cert c = read_cert(ks / host / name / "cert.pem");
    const std::string serial = serial_hex(c);
    const char* state = revoked(index, serial) ? "REVOKED" : not_after(c) < now ? "EXPIRED" : "valid";
    out << "  " << std::left << std::setw(12) << host << std::setw(32) << name << state << " until "
        << human_date(not_after(c)) << "  serial " << serial << "\n";
  }
  for (const auto& i : index) {
    if (i.revoked_at != 0) {
      out << "  revoked: " << i.name << " serial " << i.serial << " on " << human_date(from_unix(i.revoked_at)) << "\n";
    }
  }
}

}  // namespace chassis::security
