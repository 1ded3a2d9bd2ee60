#include "policy.hpp"

#include <sstream>

#include "chassis/service/topics.hpp"

namespace chassis::security {
namespace {

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string domains_xml(const Domains& d, const char* indent) {
  std::ostringstream o;
  o << indent << "<domains>";
  if (d.min == d.max) {
    o << "<id>" << d.min << "</id>";
  } else {
    o << "<id_range><min>" << d.min << "</min><max>" << d.max << "</max></id_range>";
  }
  o << "</domains>\n";
  return o.str();
}

struct TopicRule {
  std::string expression;
  std::string metadata;
  std::string data;
};

void topic_rule(std::ostringstream& o, const TopicRule& r) {
  o << "        <topic_rule>\n"
    << "          <topic_expression>" << escape(r.expression) << "</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>" << r.metadata << "</metadata_protection_kind>\n"
    << "          <data_protection_kind>" << r.data << "</data_protection_kind>\n"
    << "        </topic_rule>\n";
}

void topics_xml(std::ostringstream& o, const char* kind, const std::vector<std::string>& topics,
                const std::string& partition) {
  if (topics.empty()) return;
  o << "        <" << kind << ">\n          <topics>\n";
  for (const auto& t : topics) o << "            <topic>" << escape(t) << "</topic>\n";
  o << "          </topics>\n          <partitions><partition>" << escape(partition)
    << "</partition></partitions>\n        </" << kind << ">\n";
}

}  // namespace

const char* to_string(Level l) { return l == Level::Signed ? "signed" : "encrypted"; }

const std::vector<std::string>& command_topics() {
  namespace t = topics;
  static const std::vector<std::string> c = {
      std::string(t::operator_input.name), std::string(t::body_setpoint.name),  std::string(t::wheel_targets.name),
      std::string(t::motor_commands.name), std::string(t::estop.name),          std::string(t::recorder_command.name),
      std::string(t::replay_command.name),
  };
  return c;
}

std::string governance_xml(const Domains& domains, const Protection& p) {
  const bool cmd_signed = p.commands == Level::Signed;
  const TopicRule command{"", cmd_signed ? "SIGN_WITH_ORIGIN_AUTHENTICATION" : "ENCRYPT_WITH_ORIGIN_AUTHENTICATION",
                          cmd_signed ? "SIGN" : "ENCRYPT"};
  const TopicRule state{"*", "SIGN_WITH_ORIGIN_AUTHENTICATION", p.state == Level::Signed ? "SIGN" : "ENCRYPT"};
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Written by chassis-security from libs/service's topic table; docs/security.md. -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n    <domain_rule>\n"
    << domains_xml(domains, "      ")
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n";
  // Commands first: the first rule whose expression matches a topic is its rule.
  for (const auto& t : command_topics()) {
    TopicRule r = command;
    r.expression = t;
    topic_rule(o, r);
  }
  topic_rule(o, state);
  o << "      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return o.str();
}

std::string permissions_xml(const Grant& g, const Domains& domains) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- Written by chassis-security from libs/service's endpoint table; docs/security.md. -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n"
    << "    <grant name=\"" << escape(g.name) << "\">\n"
    << "      <subject_name>" << escape(g.subject) << "</subject_name>\n"
    << "      <validity>\n"
    << "        <not_before>" << xml_date(g.validity.not_before) << "</not_before>\n"
    << "        <not_after>" << xml_date(g.validity.not_after) << "</not_after>\n"
    << "      </validity>\n";
  if (!g.deny_publish.empty()) {
    o << "      <deny_rule>\n" << domains_xml(domains, "        ");
    topics_xml(o, "publish", g.deny_publish, g.partition);
    o << "      </deny_rule>\n";
  }
  o << "      <allow_rule>\n" << domains_xml(domains, "        ");
  topics_xml(o, "publish", g.publish, g.partition);
  topics_xml(o, "subscribe", g.subscribe, g.partition);
  o << "      </allow_rule>\n"
    << "      <default>DENY</default>\n"
    << "    </grant>\n  </permissions>\n</dds>\n";
  return o.str();
}

}  // namespace chassis::security
