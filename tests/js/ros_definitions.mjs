// The ROS types of idl/ros/ against the standard ROS 2 definitions: the
// `ros2msg` text tools/idlgen.py generates for each (what the logger writes
// as the MCAP schema), parsed by @foxglove/rosmsg as Foxglove parses a
// rosbag2 schema, must give exactly the fields, types, array lengths,
// constants and defaults of @foxglove/rosmsg-msgs-common (ROS 2 Jazzy), for
// the type and every type it uses; and the omgidl text of each must parse
// with @foxglove/omgidl-parser.
//
//   ros_probe schemas > schemas.json && node ros_definitions.mjs schemas.json
import { parse } from "@foxglove/rosmsg";
import { parseIDL } from "@foxglove/omgidl-parser";
import common from "@foxglove/rosmsg-msgs-common";
import { readFile } from "node:fs/promises";

const [file] = process.argv.slice(2);
if (!file) {
  console.error("usage: node ros_definitions.mjs SCHEMAS.json");
  process.exit(64);
}
const types = JSON.parse(await readFile(file, "utf8"));
const standard = common.ros2jazzy;
let failed = 0, compared = 0;
for (const t of types) {
  let parsed;
  try {
    parsed = parse(t.ros2msg, { ros2: true });
  } catch (e) {
    console.log(`FAIL ${t.ros_name}: ros2msg does not parse: ${e.message}`);
    ++failed;
    continue;
  }
  parsed.forEach((d, i) => {
    const name = i === 0 ? t.ros_name.replace("/msg/", "/") : d.name;
    if (name === "builtin_interfaces/Time") return;  // the parser's builtin "time" type
    const ref = standard[name];
    if (!ref) {
      console.log(`FAIL ${t.ros_name}: ${name} is not a standard ROS 2 message`);
      ++failed;
    } else if (JSON.stringify(d.definitions) !== JSON.stringify(ref.definitions)) {
      console.log(`FAIL ${t.ros_name}: ${name}\n  ours     ${JSON.stringify(d.definitions)}\n  standard ${JSON.stringify(ref.definitions)}`);
      ++failed;
    } else {
      ++compared;
    }
  });
  try {
    parseIDL(t.idl);
  } catch (e) {
    console.log(`FAIL ${t.ros_name}: its omgidl text does not parse: ${e.message}`);
    ++failed;
  }
}
if (types.length < 20) {
  console.log(`FAIL only ${types.length} ROS types`);
  ++failed;
}
console.log(failed === 0 ? `ros definitions: ${types.length} types, ${compared} definitions as the standard ones` :
                           `ros definitions: ${failed} failures`);
process.exit(failed === 0 ? 0 : 1);
