#include "host/calib/cube.hpp"

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

namespace bodybooth::calib {

std::vector<const CubeMark*> Cube::visibleIn(const std::string& camera) const {
  std::vector<const CubeMark*> out;
  for (const CubeMark& m : marks) {
    if (std::find(m.visible_in.begin(), m.visible_in.end(), camera) != m.visible_in.end()) {
      out.push_back(&m);
    }
  }
  return out;
}

std::vector<std::string> Cube::facesSeenBy(const std::string& camera) const {
  std::set<std::string> faces;
  for (const CubeMark* m : visibleIn(camera))
    faces.insert(m->face);
  return {faces.begin(), faces.end()};
}

Cube loadCube(const std::filesystem::path& path) {
  const std::string origin = path.string();
  std::ifstream in(path);
  if (!in)
    throw CalibrationError(origin + ": cannot open the cube file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {  // syntax, or a number out of range
    throw CalibrationError(origin + ": not valid JSON (" + e.what() + ")");
  }
  auto fail = [&](const std::string& where, const std::string& why) {
    throw CalibrationError(origin + ": " + where + ": " + why);
  };
  if (!j.is_object() || !j.contains("marks") || !j["marks"].is_array()) {
    fail("marks", "missing or not a list (is this a cube file?)");
  }
  Cube cube;
  if (j.contains("cube_edge_m") && j["cube_edge_m"].is_number()) {
    cube.edge_m = j["cube_edge_m"].get<double>();
  }
  std::set<int> ids;
  for (size_t i = 0; i < j["marks"].size(); ++i) {
    const nlohmann::json& m = j["marks"][i];
    const std::string where = "marks[" + std::to_string(i) + "]";
    try {
      CubeMark mark;
      mark.id = m.at("id").get<int>();
      mark.name = m.value("name", "");
      mark.face = m.at("face").get<std::string>();
      mark.row = m.at("row").get<int>();
      mark.col = m.at("col").get<int>();
      const auto& c = m.at("center_world");
      if (!c.is_array() || c.size() != 3)
        fail(where + ".center_world", "expected [x, y, z]");
      mark.centre = {c[0].get<double>(), c[1].get<double>(), c[2].get<double>()};
      for (const auto& [camera, visible] : m.at("visible_in").items()) {
        if (visible.get<bool>())
          mark.visible_in.push_back(camera);
      }
      if (!ids.insert(mark.id).second)
        fail(where + ".id", "duplicate id " + std::to_string(mark.id));
      cube.marks.push_back(std::move(mark));
    } catch (const nlohmann::json::exception& e) {
      fail(where, std::string("malformed mark (") + e.what() + ")");
    }
  }
  if (cube.marks.size() < 6) {
    fail("marks",
         "has " + std::to_string(cube.marks.size()) + " marks; calibration needs at least 6");
  }
  return cube;
}

}  // namespace bodybooth::calib
