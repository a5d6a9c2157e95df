#pragma once
// A descriptor read back through every path that stores or sends it: the descriptor JSON, the index row's
// labelling column (over the row's scalar columns), and the index entry JSON (what a Dask worker returns).

#include <functional>

#include "conformod/io/shape_json.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_index.h"

namespace conformod::test {

/// Calls check(read-back descriptor, path name) once per codec path.
inline void forEachCodecPath(const ShapeDescriptor& d,
                             const std::function<void(const ShapeDescriptor&, const char*)>& check) {
  check(descriptorFromJson(descriptorToJson(d)), "descriptor JSON");
  ShapeDescriptor viaLabelling;
  viaLabelling.kind = d.kind;
  viaLabelling.loopCount = d.loopCount;
  viaLabelling.invariants = d.invariants;
  viaLabelling.uncertainty = d.uncertainty;
  labellingFromJson(labellingToJson(d), viaLabelling);
  check(viaLabelling, "index labelling");
  IndexEntry e;
  e.path = "/entry.obj";
  e.request = "corners=auto";
  e.ok = true;
  e.descriptor = d;
  check(entryFromJson(entryToJson(e)).descriptor, "index entry JSON");
}

}  // namespace conformod::test
