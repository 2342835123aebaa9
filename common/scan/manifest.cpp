#include "common/scan/manifest.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

namespace bodybooth::scan {
namespace {

using nlohmann::json;

std::string schemaString() {
  return std::string(kManifestSchema) + "/" + std::to_string(kManifestVersion);
}

class Reader {
 public:
  explicit Reader(std::string_view origin) : origin_(origin) {}

  [[noreturn]] void fail(const std::string& where, const std::string& why) const {
    throw ScanFormatError(origin_ + ": " + (where.empty() ? "" : where + ": ") + why);
  }

  const json& member(const json& object, const std::string& where, const char* key) const {
    const auto it = object.find(key);
    if (it == object.end()) {
      fail(where, std::string("missing field '") + key + "'");
    }
    return *it;
  }

  std::string string(const json& value, const std::string& where) const {
    if (!value.is_string()) {
      fail(where, "expected a string");
    }
    return value.get<std::string>();
  }

  double number(const json& value, const std::string& where) const {
    if (!value.is_number()) {
      fail(where, "expected a number");
    }
    const double v = value.get<double>();
    if (!std::isfinite(v)) {
      fail(where, "expected a finite number");
    }
    return v;
  }

  int positiveInt(const json& value, const std::string& where) const {
    if (!value.is_number_integer() || value.get<long long>() <= 0 ||
        value.get<long long>() > 1 << 16) {
      fail(where, "expected a positive whole number of pixels (at most 65536)");
    }
    return value.get<int>();
  }

  std::string optionalString(const json& object, const std::string& where, const char* key) const {
    const auto it = object.find(key);
    return it == object.end() ? std::string{} : string(*it, where + "." + key);
  }

  StepError stepError(const json& value, const std::string& where) const {
    if (!value.is_object()) {
      fail(where, "expected an object with 'step' and 'reason'");
    }
    return StepError{string(member(value, where, "step"), where + ".step"),
                     string(member(value, where, "reason"), where + ".reason")};
  }

  // File names in a scan directory: a plain name, no directories, nothing hidden.
  std::string fileName(const json& object, const std::string& where, const char* key) const {
    std::string name = optionalString(object, where, key);
    if (!name.empty() && (name.find('/') != std::string::npos || name.front() == '.' ||
                          name.find('\\') != std::string::npos)) {
      fail(where + "." + key, "'" + name + "' is not a plain file name inside the scan directory");
    }
    return name;
  }

  LightDrift lightDrift(const json& value, const std::string& where) const {
    if (!value.is_object()) {
      fail(where, "expected an object with 'gain_rgb' and 'agreement'");
    }
    const json& gain = member(value, where, "gain_rgb");
    if (!gain.is_array() || gain.size() != 3) {
      fail(where + ".gain_rgb", "expected [red, green, blue]");
    }
    LightDrift d;
    for (int c = 0; c < 3; ++c) {
      const std::string at = where + ".gain_rgb[" + std::to_string(c) + "]";
      d.gain_rgb[c] = number(gain[c], at);
      if (!(d.gain_rgb[c] > 0)) {
        fail(at, "a gain must be positive");
      }
    }
    d.agreement = number(member(value, where, "agreement"), where + ".agreement");
    if (!(d.agreement >= 0 && d.agreement <= 1)) {
      fail(where + ".agreement", "must be in [0, 1]");
    }
    return d;
  }

  View view(const json& value, const std::string& where) const {
    if (!value.is_object()) {
      fail(where, "expected an object");
    }
    View v;
    v.camera = string(member(value, where, "camera"), where + ".camera");
    if (v.camera != "front" && v.camera != "side") {
      fail(where + ".camera", "'" + v.camera + "' is not 'front' or 'side'");
    }
    const json& size = member(value, where, "size");
    if (!size.is_array() || size.size() != 2) {
      fail(where + ".size", "expected [width, height]");
    }
    const bool failed = value.contains("error") && !value["error"].is_null();
    if (failed && size[0] == 0 && size[1] == 0) {
      v.size = {0, 0};  // a view that failed before its image was read
    } else {
      v.size = {positiveInt(size[0], where + ".size[0]"), positiveInt(size[1], where + ".size[1]")};
    }
    v.mask = fileName(value, where, "mask");
    v.overlay = fileName(value, where, "overlay");
    v.colour = fileName(value, where, "colour");
    if (const auto it = value.find("joints"); it != value.end()) {
      if (!it->is_object()) {
        fail(where + ".joints", "expected an object of name → [x, y]");
      }
      for (const auto& [name, xy] : it->items()) {
        const std::string at = where + ".joints." + name;
        if (!xy.is_array() || xy.size() != 2) {
          fail(at, "expected [x, y] in pixels");
        }
        v.joints[name] = Eigen::Vector2d(number(xy[0], at + "[0]"), number(xy[1], at + "[1]"));
      }
    }
    if (const auto it = value.find("floor_row"); it != value.end() && !it->is_null()) {
      v.floor_row = number(*it, where + ".floor_row");
      if (!(*v.floor_row >= 0 && *v.floor_row < v.size.height))
        fail(where + ".floor_row", "not a row of the view's image");
    }
    if (const auto it = value.find("cut_row"); it != value.end() && !it->is_null()) {
      v.cut_row = number(*it, where + ".cut_row");
    }
    if (const auto it = value.find("quality"); it != value.end()) {
      if (!it->is_array()) {
        fail(where + ".quality", "expected a list of flags");
      }
      for (size_t i = 0; i < it->size(); ++i) {
        v.quality.push_back(string((*it)[i], where + ".quality[" + std::to_string(i) + "]"));
      }
    }
    if (const auto it = value.find("light_drift"); it != value.end() && !it->is_null()) {
      v.light_drift = lightDrift(*it, where + ".light_drift");
    }
    if (const auto it = value.find("error"); it != value.end() && !it->is_null()) {
      v.error = stepError(*it, where + ".error");
    }
    return v;
  }

 private:
  std::string origin_;
};

json viewToJson(const View& v) {
  json j;
  j["camera"] = v.camera;
  j["size"] = {v.size.width, v.size.height};
  if (!v.mask.empty())
    j["mask"] = v.mask;
  if (!v.overlay.empty())
    j["overlay"] = v.overlay;
  if (!v.colour.empty())
    j["colour"] = v.colour;
  json joints = json::object();
  for (const auto& [name, p] : v.joints) {
    joints[name] = {p.x(), p.y()};
  }
  j["joints"] = joints;
  j["cut_row"] = v.cut_row ? json(*v.cut_row) : json(nullptr);
  if (v.floor_row)
    j["floor_row"] = *v.floor_row;
  j["quality"] = v.quality;
  if (v.light_drift) {
    const Eigen::Vector3d& g = v.light_drift->gain_rgb;
    j["light_drift"] = {{"gain_rgb", {g[0], g[1], g[2]}}, {"agreement", v.light_drift->agreement}};
  }
  j["error"] = v.error ? json{{"step", v.error->step}, {"reason", v.error->reason}} : json(nullptr);
  return j;
}

}  // namespace

std::string_view viewName(ViewId view) {
  switch (view) {
    case ViewId::Front:
      return "front";
    case ViewId::Side:
      return "side";
    case ViewId::Joint:
      return "joint";
    case ViewId::ArmsSide:
      return "arms_side";
  }
  return "unknown";
}

std::optional<ViewId> parseViewName(std::string_view name) {
  for (const ViewId v : kAllViews) {
    if (viewName(v) == name)
      return v;
  }
  return std::nullopt;
}

std::string_view cameraOf(ViewId view) {
  return view == ViewId::Side ? "side" : "front";
}

std::string toJson(const Manifest& m) {
  json j;
  j["schema"] = schemaString();
  j["scan_id"] = m.scan_id;
  j["appliance_id"] = m.appliance_id;
  j["calibration_id"] = m.calibration_id;
  j["config_digest"] = m.config_digest;
  j["created_utc"] = m.created_utc;
  j["skew_ms"] = m.skew_ms ? json(*m.skew_ms) : json(nullptr);
  json views = json::object();
  for (const auto& [id, view] : m.views) {
    views[std::string(viewName(id))] = viewToJson(view);
  }
  j["views"] = views;
  j["body"] = m.body;
  json errors = json::array();
  for (const StepError& e : m.errors) {
    errors.push_back({{"step", e.step}, {"reason", e.reason}});
  }
  j["errors"] = errors;
  return j.dump(2) + "\n";
}

Manifest manifestFromJson(std::string_view text, std::string_view origin) {
  const Reader r(origin);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // syntax, or a number out of range
    r.fail("", std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) {
    r.fail("", "expected a JSON object");
  }
  const auto schema_it = j.find("schema");
  if (schema_it == j.end() || !schema_it->is_string()) {
    r.fail("", "not a bodybooth scan manifest (no 'schema' field)");
  }
  const std::string schema = schema_it->get<std::string>();
  const std::string prefix = std::string(kManifestSchema) + "/";
  if (schema.rfind(prefix, 0) != 0) {
    r.fail("schema",
           "'" + schema + "' is not a bodybooth scan manifest (expected '" + schemaString() + "')");
  }
  int version = 0;
  try {
    size_t used = 0;
    version = std::stoi(schema.substr(prefix.size()), &used);
    if (used != schema.size() - prefix.size())
      version = 0;
  } catch (const std::exception&) {
    version = 0;
  }
  if (version <= 0) {
    r.fail("schema", "'" + schema + "' has no valid version number");
  }
  if (version > kManifestVersion) {
    r.fail("schema", "version " + std::to_string(version) + " is newer than this build reads (" +
                         std::to_string(kManifestVersion) + ")");
  }

  Manifest m;
  m.scan_id = r.string(r.member(j, "", "scan_id"), "scan_id");
  if (!isUuid(m.scan_id)) {
    r.fail("scan_id", "'" + m.scan_id + "' is not a UUID");
  }
  m.appliance_id = r.optionalString(j, "", "appliance_id");
  m.calibration_id = r.optionalString(j, "", "calibration_id");
  m.config_digest = r.optionalString(j, "", "config_digest");
  m.created_utc = r.optionalString(j, "", "created_utc");
  if (const auto it = j.find("skew_ms"); it != j.end() && !it->is_null()) {
    m.skew_ms = r.number(*it, "skew_ms");
  }
  const json& views = r.member(j, "", "views");
  if (!views.is_object()) {
    r.fail("views", "expected an object of view name → view");
  }
  for (const auto& [name, value] : views.items()) {
    const auto id = parseViewName(name);
    if (!id) {
      r.fail("views." + name, "unknown view (expected front, side, joint or arms_side)");
    }
    m.views[*id] = r.view(value, "views." + name);
  }
  if (const auto it = j.find("body"); it != j.end()) {
    if (!it->is_object()) {
      r.fail("body", "expected an object of parameter → number");
    }
    for (const auto& [name, value] : it->items()) {
      m.body[name] = r.number(value, "body." + name);
    }
  }
  if (const auto it = j.find("errors"); it != j.end()) {
    if (!it->is_array()) {
      r.fail("errors", "expected a list");
    }
    for (size_t i = 0; i < it->size(); ++i) {
      m.errors.push_back(r.stepError((*it)[i], "errors[" + std::to_string(i) + "]"));
    }
  }
  return m;
}

std::string newScanId() {
  std::random_device device;
  std::mt19937_64 engine((static_cast<uint64_t>(device()) << 32) ^ device());
  std::uniform_int_distribution<uint64_t> dist;
  uint64_t hi = dist(engine);
  uint64_t lo = dist(engine);
  hi = (hi & ~0xF000ULL) | 0x4000ULL;              // version 4
  lo = (lo & ~(0xC0ULL << 56)) | (0x80ULL << 56);  // RFC 4122 variant
  char text[37];
  std::snprintf(text, sizeof(text), "%08x-%04x-%04x-%04x-%012llx", static_cast<unsigned>(hi >> 32),
                static_cast<unsigned>((hi >> 16) & 0xFFFF), static_cast<unsigned>(hi & 0xFFFF),
                static_cast<unsigned>(lo >> 48),
                static_cast<unsigned long long>(lo & 0xFFFFFFFFFFFFULL));
  return text;
}

bool isUuid(std::string_view text) {
  if (text.size() != 36)
    return false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (i == 8 || i == 13 || i == 18 || i == 23) {
      if (c != '-')
        return false;
    } else if (!std::isxdigit(static_cast<unsigned char>(c))) {
      return false;
    }
  }
  return true;
}

}  // namespace bodybooth::scan
