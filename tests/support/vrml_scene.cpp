#include "tests/support/vrml_scene.hpp"

#include <Eigen/Geometry>
#include <cctype>
#include <stdexcept>

namespace bodybooth::testing {
namespace {

std::vector<std::string> tokenize(const std::string& text) {
  std::vector<std::string> tokens;
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '#') {
      while (i < text.size() && text[i] != '\n')
        ++i;
    } else if (std::isspace(static_cast<unsigned char>(c)) || c == ',') {
      ++i;
    } else if (c == '{' || c == '}' || c == '[' || c == ']') {
      tokens.emplace_back(1, c);
      ++i;
    } else if (c == '"') {
      std::string s = "\"";
      ++i;
      while (i < text.size() && text[i] != '"') {
        if (text[i] == '\\' && i + 1 < text.size())
          ++i;
        s += text[i++];
      }
      ++i;
      tokens.push_back(s);
    } else {
      const size_t start = i;
      while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i])) &&
             std::string("{}[],\"#").find(text[i]) == std::string::npos)
        ++i;
      tokens.push_back(text.substr(start, i - start));
    }
  }
  return tokens;
}

bool isScalar(const std::string& t) {
  if (t.empty())
    return false;
  if (t[0] == '"' || t == "TRUE" || t == "FALSE" || t == "NULL")
    return true;
  return std::isdigit(static_cast<unsigned char>(t[0])) || t[0] == '-' || t[0] == '+' ||
         t[0] == '.';
}

class Parser {
 public:
  explicit Parser(std::vector<std::string> tokens) : t_(std::move(tokens)) {}

  VrmlScene parse() {
    VrmlScene scene;
    while (pos_ < t_.size()) {
      if (t_[pos_] == "PROTO") {
        skipProto();
        continue;
      }
      scene.roots.push_back(node(scene));
    }
    return scene;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("VRML token " + std::to_string(pos_) + ": " + what);
  }
  const std::string& peek() const {
    if (pos_ >= t_.size())
      fail("unexpected end of file");
    return t_[pos_];
  }
  std::string next() {
    std::string s = peek();
    ++pos_;
    return s;
  }
  void expect(const std::string& s) {
    if (next() != s)
      fail("expected " + s);
  }
  void skipBalanced(const std::string& open, const std::string& close) {
    expect(open);
    int depth = 1;
    while (depth > 0) {
      const std::string s = next();
      depth += s == open ? 1 : s == close ? -1 : 0;
    }
  }
  void skipProto() {
    next();  // PROTO
    next();  // name
    skipBalanced("[", "]");
    skipBalanced("{", "}");
  }
  VrmlNodePtr node(VrmlScene& scene) {
    std::string def;
    if (peek() == "USE") {
      next();
      const std::string name = next();
      const auto it = scene.defs.find(name);
      if (it == scene.defs.end())
        fail("USE of undefined " + name);
      return it->second;
    }
    if (peek() == "DEF") {
      next();
      def = next();
    }
    auto n = std::make_shared<VrmlNode>();
    n->type = next();
    n->def = def;
    expect("{");
    while (peek() != "}") {
      const std::string field = next();
      VrmlField& value = n->fields[field];
      if (peek() == "[") {
        next();
        while (peek() != "]") {
          if (isScalar(peek()))
            value.scalars.push_back(unquote(next()));
          else
            value.nodes.push_back(node(scene));
        }
        next();
      } else if (isScalar(peek())) {
        while (pos_ < t_.size() && isScalar(peek()))
          value.scalars.push_back(unquote(next()));
      } else {
        value.nodes.push_back(node(scene));
      }
    }
    next();
    if (!def.empty())
      scene.defs[def] = n;
    return n;
  }
  static std::string unquote(const std::string& s) {
    return !s.empty() && s[0] == '"' ? s.substr(1) : s;
  }

  std::vector<std::string> t_;
  size_t pos_ = 0;
};

using Affine = Eigen::Affine3d;

Eigen::Vector3d vec3(const VrmlNode& n, const std::string& field, const Eigen::Vector3d& dflt) {
  const auto v = n.numbers(field);
  return v.size() == 3 ? Eigen::Vector3d(v[0], v[1], v[2]) : dflt;
}

void walk(const VrmlNode& n, const Affine& parent, const std::string& segment,
          std::map<std::string, std::vector<Eigen::Vector3d>>& out) {
  Affine m = parent;
  std::string seg = segment;
  if (n.type == "Transform" || n.type == "Joint") {
    const Eigen::Vector3d t = vec3(n, "translation", Eigen::Vector3d::Zero());
    const Eigen::Vector3d c = vec3(n, "center", Eigen::Vector3d::Zero());
    Eigen::AngleAxisd r(0, Eigen::Vector3d::UnitZ());
    const auto rot = n.numbers("rotation");
    if (rot.size() == 4 && Eigen::Vector3d(rot[0], rot[1], rot[2]).norm() > 0)
      r = Eigen::AngleAxisd(rot[3], Eigen::Vector3d(rot[0], rot[1], rot[2]).normalized());
    m = parent * Eigen::Translation3d(t + c) * r * Eigen::Translation3d(-c);
  }
  if (n.type == "Segment")
    seg = n.string("name");
  if (n.type == "Coordinate") {
    const auto p = n.numbers("point");
    for (size_t i = 0; i + 2 < p.size(); i += 3)
      out[seg].push_back(m * Eigen::Vector3d(p[i], p[i + 1], p[i + 2]));
  }
  for (const char* f : {"children", "humanoidBody", "geometry", "coord"}) {
    const auto it = n.fields.find(f);
    if (it == n.fields.end())
      continue;
    for (const auto& child : it->second.nodes)
      walk(*child, m, seg, out);
  }
}

}  // namespace

std::vector<double> VrmlNode::numbers(const std::string& field) const {
  std::vector<double> v;
  const auto it = fields.find(field);
  if (it == fields.end())
    return v;
  for (const std::string& s : it->second.scalars)
    v.push_back(std::stod(s));
  return v;
}

std::string VrmlNode::string(const std::string& field) const {
  const auto it = fields.find(field);
  return it == fields.end() || it->second.scalars.empty() ? std::string()
                                                          : it->second.scalars.front();
}

VrmlScene parseVrml(const std::string& text) {
  return Parser(tokenize(text)).parse();
}

std::map<std::string, std::vector<Eigen::Vector3d>> segmentPoints(const VrmlScene& scene) {
  std::map<std::string, std::vector<Eigen::Vector3d>> out;
  for (const auto& root : scene.roots) {
    if (root->type == "Humanoid")
      walk(*root, Affine::Identity(), "", out);
  }
  return out;
}

}  // namespace bodybooth::testing
