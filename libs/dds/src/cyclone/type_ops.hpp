// What the generated glue (tools/idlgen.py cyclone) provides per topic type.
#pragma once

#include <cstddef>

#include <dds/dds.h>

#include "chassis/msg/types.hpp"

namespace chassis::dds::cyclone {

struct TypeOps {
  const dds_topic_descriptor_t* descriptor;  // idlc's <T>_desc
  std::size_t size;                          // sizeof the C struct
  void (*to_vendor)(const void* neutral, void* vendor);
  void (*from_vendor)(const void* vendor, void* neutral);
  // The C struct holds pointers (unbounded strings, sequences: ROS types).
  // to_vendor allocates them with dds_alloc / dds_string_dup; the backend
  // frees a sample's contents (dds_sample_free) once it is written or read.
  bool dynamic = false;
};

const TypeOps& type_ops(msg::TypeId id);

}  // namespace chassis::dds::cyclone
