// The machine-readable description of a body for `drape body --json`:
// measurements and landmarks under the names the language uses.
#pragma once
#include <nlohmann/json.hpp>

#include "runtime/body/body.h"

namespace drape::runtime {

// {"description", "human", "warnings": [...], "measurements": {"body.NAME": metres},
//  "landmarks": {name: {"kind": "point"|"ring"|"chain", "point": [x,y,z],
//  "normal": [...], ring: "center", "radius_x", "radius_z"; chain: "chain",
//  "radius"}}, "joints": [{"name", "position", "parent"}], "mesh":
//  {"vertices", "triangles"}}
nlohmann::json describe_body_json(const Body& body);

}  // namespace drape::runtime
