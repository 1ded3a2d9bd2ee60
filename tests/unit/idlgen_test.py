#!/usr/bin/env python3
"""tools/idlgen.py: what it refuses (with file and line) and what it makes of
the IDL constructs the ROS types add: nested ROS modules, unbounded strings,
sequences, constants modules, defaults."""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
IDLGEN = os.path.join(HERE, "..", "..", "tools", "idlgen.py")

ROS = """
module demo_msgs { module msg { module dds_ {
  module Sample_Constants { const octet LOW = 0; const octet HIGH = 9; };
  @final struct Item_ { string key; @default(value=1.5) double weight; };
  @final struct Sample_ { octet level; sequence<Item_> items; sequence<string> names; sequence<float> values;
                          double grid[4]; };
}; }; };
"""


def run(what, text):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "t.idl")
        with open(path, "w") as f:
            f.write(text)
        p = subprocess.run([sys.executable, IDLGEN, what, path], capture_output=True, text=True)
        return p.returncode, p.stdout, p.stderr


class Refused(unittest.TestCase):
    def refused(self, text, message, line=None):
        rc, _, err = run("types", text)
        self.assertEqual(rc, 1, err)
        self.assertIn(message, err)
        if line is not None:
            self.assertIn(f"t.idl:{line}:", err)

    def test_sequences_and_unbounded_strings_stay_out_of_the_stacks_own_types(self):
        self.refused("module chassis {\n@final struct A {\n sequence<double> v;\n};\n};",
                     "sequences are not allowed in the stack's own types", 3)
        self.refused("module chassis {\n@final struct A {\n string s;\n};\n};",
                     "unbounded strings are not allowed in the stack's own types", 3)

    def test_modules_other_than_the_two_families(self):
        self.refused("module other { @final struct A { double x; }; };", "every definition must be in module chassis")
        self.refused("module p { module msg { module dds_ { @final struct A { double x; }; }; }; };",
                     "a ROS message is <package>::msg::dds_::<Name>_")
        self.refused("module p { module msg { module dds_ { const octet K = 1; @final struct A_ { double x; }; }; }; };",
                     "a ROS constant sits in module <Name>_Constants")

    def test_constructs_the_glue_does_not_handle(self):
        ros = "module p {{ module msg {{ module dds_ {{ @final struct A_ {{ {} }}; }}; }}; }};"
        self.refused(ros.format("sequence<sequence<double> > v;"), "sequences of sequences are not supported")
        self.refused(ros.format("sequence<double, 5> v;"), "bounded sequences are not supported")
        self.refused(ros.format("sequence<double> v[3];"), "arrays of sequences are not supported")
        self.refused(ros.format("@default(value=1) string s;"), "@default applies to a primitive field only")
        self.refused(ros.format("@key double v;"), "the only field annotation supported is @default")

    def test_ros_types_hold_no_stack_types(self):
        self.refused("module chassis { @final struct B { double x; }; };\n"
                     "module p { module msg { module dds_ { @final struct A_ { chassis::B inner; }; }; }; };",
                     "a ROS message holds only primitives, strings and ROS messages")


class Generated(unittest.TestCase):
    def test_cpp_types_names_and_schemas(self):
        rc, out, err = run("types", ROS)
        self.assertEqual(rc, 0, err)
        self.assertIn("namespace demo_msgs::msg {", out)
        self.assertIn("struct Sample {\n  static constexpr std::uint8_t LOW = 0;", out)
        self.assertIn("  std::vector<demo_msgs::msg::Item> items{};", out)
        self.assertIn("  std::vector<std::string> names{};", out)
        self.assertIn("  double weight{1.5};", out)
        self.assertIn('name = "demo_msgs::msg::dds_::Sample_";', out)
        self.assertIn("TypeId::demo_msgs_msg_Sample", out)
        self.assertIn('ros_name = "demo_msgs/msg/Sample";', out)
        ros2msg = ("byte LOW=0\nbyte HIGH=9\nbyte level\ndemo_msgs/Item[] items\nstring[] names\nfloat32[] values\n"
                   "float64[4] grid\n" + "=" * 80 + "\nMSG: demo_msgs/Item\nstring key\nfloat64 weight 1.5\n")
        self.assertIn('ros2msg = R"msg(' + ros2msg + ')msg";', out)
        self.assertIn("    sequence<Item_> items;", out)  # the omgidl text

    def test_glue_copies_sequences_for_each_vendor(self):
        rc, fast, err = run("fastdds", ROS)
        self.assertEqual(rc, 0, err)
        self.assertIn("out.names() = in.names;", fast)
        self.assertIn("out.items().resize(in.items.size());", fast)
        rc, cyc, err = run("cyclone", ROS)
        self.assertEqual(rc, 0, err)
        self.assertIn("dds_alloc(n * sizeof(*out.items._buffer))", cyc)
        self.assertIn("out.names._buffer[k] = dds_string_dup(in.names[k].c_str());", cyc)
        self.assertIn("out.key = in.key != nullptr ? in.key : \"\";", cyc)
        # Samples of types with pointers are freed by the backend once used.
        self.assertIn("static_cast<msg::demo_msgs::msg::Sample*>(n)); }, true},", cyc)


if __name__ == "__main__":
    unittest.main()
