#pragma once
// The XML world format (documented in worlds/README.md): strict reading with file:line errors,
// library files by relative include, and lossless writing.
#include <cstddef>
#include <string>

#include "afford/world.hpp"

namespace afford {

// Bounds on what a world file may ask of the reader; beyond any of them a file is refused.
struct XmlLimits {
  std::size_t max_file_bytes = 4u << 20;  // per file
  int max_include_depth = 8;              // include chains
  int max_element_depth = 8;              // nesting of XML elements within one file
  std::size_t max_objects = 10000;        // objects in the whole world
  double max_extent = 1000.0;             // m; |position| and dimensions beyond are refused
};

// Reads a world file; includes resolve relative to the including file and must stay inside the
// folder of `path`. Throws WorldFormatError "file:line: what was expected, what came".
WorldSpec load_world_xml(const std::string& path, const XmlLimits& limits = {});
// Reads a world from text; `path` names it in messages and is where relative includes start.
WorldSpec parse_world_xml(const std::string& text, const std::string& path, const XmlLimits& limits = {});
// The world as XML: fully resolved (no includes or templates), every number exact, so that
// parse_world_xml(world_to_xml(s)) == s.
std::string world_to_xml(const WorldSpec& spec);
// Writes world_to_xml(spec) to a file; throws std::runtime_error naming the path when it cannot.
void save_world_xml(const WorldSpec& spec, const std::string& path);

// Exact equality of world specs (every field and number bit for bit), for round-trip checks.
bool operator==(const Pose& a, const Pose& b);
bool operator==(const Shape& a, const Shape& b);
bool operator==(const ObjectSpec& a, const ObjectSpec& b);
bool operator==(const PhysicsConfig& a, const PhysicsConfig& b);
bool operator==(const WorldSpec& a, const WorldSpec& b);

}  // namespace afford
