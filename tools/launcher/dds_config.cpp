#include "dds_config.hpp"

#include <tinyxml2.h>

#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>

namespace chassis::launcher {
namespace {

using tinyxml2::XMLDocument;
using tinyxml2::XMLElement;

// The element at `path` below `from`; the message says which part of the
// shipped file the rewrite relies on, so whoever changed it knows what broke.
XMLElement* require(XMLElement* from, std::initializer_list<const char*> path, const std::string& source) {
  XMLElement* e = from;
  std::string where = from->Name();
  for (const char* name : path) {
    where += std::string("/") + name;
    e = e->FirstChildElement(name);
    if (e == nullptr) {
      throw std::runtime_error(source + ": no <" + where +
                               "> element; the per-host DDS configuration is derived from it (tools/launcher/dds_config.cpp)");
    }
  }
  return e;
}

XMLElement* add(XMLDocument& doc, XMLElement* parent, const char* name, const char* text = nullptr) {
  XMLElement* e = doc.NewElement(name);
  if (text != nullptr) e->SetText(text);
  parent->InsertEndChild(e);
  return e;
}

void add_udp_locator(XMLDocument& doc, XMLElement* list, const std::string& address) {
  add(doc, add(doc, add(doc, list, "locator"), "udpv4"), "address", address.c_str());
}

void cyclone(XMLDocument& doc, const Deployment& d, const HostSpec& host, const std::string& source) {
  XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "CycloneDDS") {
    throw std::runtime_error(source + ": expected a <CycloneDDS> document");
  }
  XMLElement* domain = require(root, {"Domain"}, source);
  // Cyclone uses one interface; with several it picks one arbitrarily
  // (docs/architecture.md §7), so it is pinned, and with multicast off
  // discovery runs on the peers below whatever the network offers.
  XMLElement* interfaces = require(domain, {"General", "Interfaces"}, source);
  interfaces->DeleteChildren();
  XMLElement* nic = add(doc, interfaces, "NetworkInterface");
  if (!host.interface.empty()) nic->SetAttribute("name", host.interface.c_str());
  nic->SetAttribute("address", host.address.c_str());
  nic->SetAttribute("multicast", "false");
  require(domain, {"General", "AllowMulticast"}, source)->SetText("false");
  XMLElement* peers = require(domain, {"Discovery", "Peers"}, source);
  peers->DeleteChildren();
  for (const auto& h : d.hosts) add(doc, peers, "Peer")->SetAttribute("address", h.address.c_str());
}

void fastdds(XMLDocument& doc, const Deployment& d, const HostSpec& host, const std::string& source) {
  XMLElement* root = doc.RootElement();
  if (root == nullptr || std::string(root->Name()) != "dds") throw std::runtime_error(source + ": expected a <dds> document");
  XMLElement* profiles = require(root, {"profiles"}, source);
  XMLElement* participant = nullptr;
  for (XMLElement* p = profiles->FirstChildElement("participant"); p != nullptr; p = p->NextSiblingElement("participant")) {
    if (const char* n = p->Attribute("profile_name"); n != nullptr && std::string(n) == "chassis") participant = p;
  }
  if (participant == nullptr) throw std::runtime_error(source + ": no <participant profile_name=\"chassis\">");
  XMLElement* rtps = require(participant, {"rtps"}, source);
  const char* transport_id = require(rtps, {"userTransports", "transport_id"}, source)->GetText();
  if (transport_id == nullptr) throw std::runtime_error(source + ": empty <userTransports><transport_id>");
  XMLElement* descriptor = nullptr;
  for (XMLElement* t = require(profiles, {"transport_descriptors"}, source)->FirstChildElement("transport_descriptor");
       t != nullptr; t = t->NextSiblingElement("transport_descriptor")) {
    const char* id = require(t, {"transport_id"}, source)->GetText();
    if (id != nullptr && std::string(id) == transport_id) descriptor = t;
  }
  if (descriptor == nullptr) {
    throw std::runtime_error(source + ": no <transport_descriptor> with transport_id '" + transport_id + "'");
  }
  // Fast DDS uses every interface unless whitelisted; the locators carry the
  // host's address so that peers on other computers are told one they reach.
  XMLElement* whitelist = require(descriptor, {"interfaceWhiteList"}, source);
  whitelist->DeleteChildren();
  add(doc, whitelist, "address", host.address.c_str());
  XMLElement* metatraffic = require(rtps, {"builtin", "metatrafficUnicastLocatorList"}, source);
  metatraffic->DeleteChildren();
  add_udp_locator(doc, metatraffic, host.address);
  XMLElement* initial = require(rtps, {"builtin", "initialPeersList"}, source);
  initial->DeleteChildren();
  for (const auto& h : d.hosts) add_udp_locator(doc, initial, h.address);
  XMLElement* unicast = require(rtps, {"defaultUnicastLocatorList"}, source);
  unicast->DeleteChildren();
  add_udp_locator(doc, unicast, host.address);
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read the shipped DDS configuration '" + path + "' (set CHASSIS_DEPLOY_DIR?)");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::string vendor_config_for_host(const Deployment& d, const HostSpec& host, dds::Vendor vendor,
                                   const std::string& shipped_xml, const std::string& source) {
  XMLDocument doc;
  if (doc.Parse(shipped_xml.c_str(), shipped_xml.size()) != tinyxml2::XML_SUCCESS) {
    throw std::runtime_error(source + ": not well-formed XML: " + doc.ErrorStr());
  }
  if (vendor == dds::Vendor::CycloneDds) {
    cyclone(doc, d, host, source);
  } else {
    fastdds(doc, d, host, source);
  }
  std::string peers;
  for (const auto& h : d.hosts) peers += (peers.empty() ? "" : ", ") + h.name + " " + h.address;
  const std::string note = "\n  Generated by chassis-launch for host '" + host.name + "' (" + host.address +
                           (host.interface.empty() ? "" : ", " + host.interface) + ") of deployment '" + d.name +
                           "'\n  (" + d.file.string() + ") from " + source +
                           ": its network settings rewritten, everything else as shipped.\n  Peers: " + peers +
                           ".\n  Regenerated at every launch and install; edit the shipped file, not this one.\n";
  auto* comment = doc.NewComment(note.c_str());
  if (auto* first = doc.FirstChild(); first != nullptr && first->ToDeclaration() != nullptr) {
    doc.InsertAfterChild(first, comment);
  } else {
    doc.InsertFirstChild(comment);
  }
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

void write_vendor_configs(const Deployment& d, const HostSpec& host, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  for (auto vendor : {dds::Vendor::CycloneDds, dds::Vendor::FastDds}) {
    const std::string source = dds::shipped_vendor_config(vendor);
    const std::string xml = vendor_config_for_host(d, host, vendor, read_text(source), source);
    const auto path = dir / std::string(dds::vendor_config_name(vendor));
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << xml;
    if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
  }
}

}  // namespace chassis::launcher
