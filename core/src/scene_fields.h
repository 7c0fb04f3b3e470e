// The keys of a scene file's top level and the fields of its "camera", "world" and "render" blocks,
// as one table each. The loader reads the blocks through them (names, ranges, the wording of its
// messages), the saver writes them, and the JSON Schema (scene_schema.cpp) describes them, so the
// three cannot drift apart. Node and material parameters are rows of the node table instead.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>

#include "procsdf/scene.h"

namespace procsdf {

// One top-level key: its name and what it holds, in the order the loader lists the keys.
struct SceneKey {
  std::string name;
  std::string doc;
};
const std::vector<SceneKey>& scene_keys();

// One field of a block. Its JSON type follows from the member it fills: a double is a number, an
// int or a uint32 an integer, a bool a boolean, a dvec3 an array of 3 numbers, an optional dvec3
// the same or null (unset), a string one of `choices`. Its default is the member's value in a
// default-constructed Block, so scene.h stays the one place that says it.
template <class Block>
struct BlockField {
  using Member = std::variant<double Block::*, int Block::*, std::uint32_t Block::*, bool Block::*,
                              glm::dvec3 Block::*, std::optional<glm::dvec3> Block::*, std::string Block::*>;
  std::string key;
  Member member;
  std::string what;  // how the loader's messages name it: "camera fov_y (degrees)"
  double min = 0;    // inclusive, per component of a vector; unused for a boolean or a choice
  double max = 0;
  std::vector<std::string> choices;  // a string's allowed values
  std::string doc;                   // what it means, for the schema's description
};

const std::vector<BlockField<Camera>>& camera_fields();
const std::vector<BlockField<World>>& world_fields();
const std::vector<BlockField<RenderSettings>>& render_fields();

// The keys of a block's fields, in table order (the order the loader lists them in messages and
// the saver writes them).
template <class Block>
std::vector<std::string> field_keys(const std::vector<BlockField<Block>>& fields) {
  std::vector<std::string> keys;
  for (const BlockField<Block>& f : fields) keys.push_back(f.key);
  return keys;
}

}  // namespace procsdf
