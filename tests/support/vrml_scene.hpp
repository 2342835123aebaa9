// A small VRML97 reader for tests: parses the node graph a bodybooth model uses (PROTO
// declarations are skipped, their instances read as plain nodes), and evaluates the
// Transform/Joint hierarchy so that a test can see where every Segment's vertices end up.
// Not a general VRML implementation: an independent check of what the exporter means.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace bodybooth::testing {

struct VrmlNode;
using VrmlNodePtr = std::shared_ptr<VrmlNode>;

struct VrmlField {
  std::vector<std::string> scalars;  // numbers, strings (unquoted), TRUE/FALSE
  std::vector<VrmlNodePtr> nodes;
};

struct VrmlNode {
  std::string type;
  std::string def;
  std::map<std::string, VrmlField> fields;
  std::vector<double> numbers(const std::string& field) const;
  std::string string(const std::string& field) const;
};

struct VrmlScene {
  std::vector<VrmlNodePtr> roots;
  std::map<std::string, VrmlNodePtr> defs;
};

// Throws std::runtime_error with the token position on a syntax error.
VrmlScene parseVrml(const std::string& text);

// World positions of every coordinate under each Segment (by the Segment's `name`),
// composing Transform and Joint nodes (translation, centre, rotation) from the roots down.
std::map<std::string, std::vector<Eigen::Vector3d>> segmentPoints(const VrmlScene& scene);

}  // namespace bodybooth::testing
