#include "host/export/skin.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <stdexcept>

namespace bodybooth::exporter {
namespace {

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// A joint's claim on the surface around it (skin.hpp).
struct Claim {
  Vec3 centre;
  Vec3 axis;          // unit, towards the child joint
  double half_width;  // h: the band's half length along the axis
  double gate;        // g: no claim beyond this distance from the axis
  double operator()(const Vec3& p) const {
    const Vec3 q = p - centre;
    const double t = q.dot(axis);
    const double rho = (q - t * axis).norm();
    return smoothstep(t / (2 * half_width) + 0.5) * (1 - smoothstep((rho - gate) / (0.6 * gate)));
  }
};

// A vertex's four largest weights of `w` (one per joint), renormalised. Unused slots: joint
// 0 (HumanoidRoot, which bears no surface) with no weight, as glTF asks; the weights summed
// in float come to 1, as its validator checks.
void fourLargest(const std::vector<double>& w, std::array<uint8_t, 4>& influence,
                 std::array<float, 4>& weight) {
  std::array<size_t, 4> top{};
  std::array<double, 4> tw{};
  for (size_t q = 0; q < w.size(); ++q) {
    for (size_t slot = 0; slot < 4; ++slot) {
      if (w[q] > tw[slot]) {
        for (size_t s = 3; s > slot; --s) {
          tw[s] = tw[s - 1];
          top[s] = top[s - 1];
        }
        tw[slot] = w[q];
        top[slot] = q;
        break;
      }
    }
  }
  const double sum = tw[0] + tw[1] + tw[2] + tw[3];
  for (size_t s = 0; s < 4; ++s) {
    influence[s] = static_cast<uint8_t>(tw[s] > 0 ? top[s] : 0);
    weight[s] = static_cast<float>(tw[s] / sum);
  }
  weight[0] = 1.0f - (weight[1] + weight[2] + weight[3]);
}

// Where each patch sits in the atlas, in pixels, inside a border of replicated texels (so
// that filtering at a patch's edge never reaches its neighbour).
constexpr int kAtlasBorder = 2;

cv::Mat packAtlas(const std::vector<SegmentTexture>& textures,
                  std::map<std::string, cv::Rect>& where) {
  if (textures.empty())
    return {};
  std::vector<size_t> order(textures.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return textures[a].image.rows > textures[b].image.rows; });
  int widest = 0;
  for (const SegmentTexture& t : textures)
    widest = std::max(widest, t.image.cols + 2 * kAtlasBorder);
  // Shelves, tallest first, on the narrowest power-of-two sheet that is at least as wide as
  // the packing is high (powers of two: what every GPU mipmaps).
  int width = 1, height = 0;
  while (width < widest)
    width *= 2;
  for (;; width *= 2) {
    int x = 0, y = 0, shelf = 0;
    for (size_t i : order) {
      const cv::Mat& img = textures[i].image;
      const int w = img.cols + 2 * kAtlasBorder, h = img.rows + 2 * kAtlasBorder;
      if (x + w > width) {
        x = 0;
        y += shelf;
        shelf = 0;
      }
      where[textures[i].segment] = cv::Rect(x + kAtlasBorder, y + kAtlasBorder, img.cols, img.rows);
      x += w;
      shelf = std::max(shelf, h);
    }
    height = y + shelf;
    if (height <= width)
      break;
  }
  int pot = 1;
  while (pot < height)
    pot *= 2;
  height = pot;
  cv::Mat atlas(height, width, CV_8UC3, cv::Scalar::all(0));
  for (const SegmentTexture& t : textures) {
    const cv::Rect r = where.at(t.segment);
    cv::Mat bordered;
    cv::copyMakeBorder(t.image, bordered, kAtlasBorder, kAtlasBorder, kAtlasBorder, kAtlasBorder,
                       cv::BORDER_REPLICATE);
    bordered.copyTo(
        atlas(cv::Rect(r.x - kAtlasBorder, r.y - kAtlasBorder, bordered.cols, bordered.rows)));
  }
  return atlas;
}

// Where two patches share a ring (each piece ends on its neighbour's first slice), their
// vertices lie at the same points but were each given their own patch's normal and weights:
// shading would crease there (a ring at every joint) and a bend could part them. Such
// vertices get one normal and one set of weights, the mean of theirs; they stay separate
// vertices only for their textures' coordinates.
void weldSeams(SkinnedMesh& mesh) {
  constexpr double kSame = 1e-5;  // 0.01 mm: the same slice's point, not a neighbour
  using Key = std::array<int64_t, 3>;
  std::vector<std::pair<Key, size_t>> keyed(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Vec3 q = mesh.vertices[v] / kSame;
    keyed[v] = {{std::llround(q.x()), std::llround(q.y()), std::llround(q.z())}, v};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<double> w(mesh.joints.size());
  std::vector<size_t> same;
  for (size_t i = 0; i < keyed.size();) {
    size_t end = i + 1;
    while (end < keyed.size() && keyed[end].first == keyed[i].first)
      ++end;
    same.clear();
    for (size_t k = i; k < end; ++k)
      same.push_back(keyed[k].second);
    i = end;
    if (same.size() < 2)
      continue;
    Vec3 n = Vec3::Zero();
    std::fill(w.begin(), w.end(), 0.0);
    for (size_t v : same) {
      n += mesh.normals[v];
      for (size_t s = 0; s < 4; ++s)
        w[mesh.influence[v][s]] += static_cast<double>(mesh.weight[v][s]);
    }
    std::array<uint8_t, 4> influence{};
    std::array<float, 4> weight{};
    fourLargest(w, influence, weight);
    const Vec3 unit = n.norm() > 1e-12 ? Vec3(n.normalized()) : mesh.normals[same[0]];
    for (size_t v : same) {
      mesh.normals[v] = unit;
      mesh.influence[v] = influence;
      mesh.weight[v] = weight;
    }
  }
}

}  // namespace

SkinnedMesh buildSkinnedMesh(const recon::Body& body, const std::vector<Mesh>& meshes,
                             const HumanoidFrame& frame,
                             const std::vector<SegmentTexture>& textures) {
  SkinnedMesh out;
  std::map<std::string, int> index;
  for (const HumanoidJoint& j : loa1Joints()) {
    if (!body.joints.contains(j.centre))
      continue;  // a scan without legs
    index[j.name] = static_cast<int>(out.joints.size());
    out.joints.push_back({j.name, j.parent.empty() ? -1 : index.at(j.parent),
                          frame.toHumanoid(body.joints.at(j.centre))});
  }
  const int n_joints = static_cast<int>(out.joints.size());
  // The tree the weights flow down: H-Anim's, but HumanoidRoot carries no surface, so the
  // l5's lower band blends with the pelvis (sacroiliac) below it.
  std::vector<int> blend_parent(static_cast<size_t>(n_joints), -1);
  std::vector<std::vector<int>> blend_children(static_cast<size_t>(n_joints));
  const int sacroiliac = index.at("sacroiliac");
  for (int j = 0; j < n_joints; ++j) {
    int p = out.joints[static_cast<size_t>(j)].parent;
    if (p < 0 || j == sacroiliac)
      continue;
    if (out.joints[static_cast<size_t>(p)].name == "HumanoidRoot")
      p = sacroiliac;
    blend_parent[static_cast<size_t>(j)] = p;
    blend_children[static_cast<size_t>(p)].push_back(j);
  }

  std::map<std::string, const Mesh*> by_segment;
  for (const Mesh& m : meshes)
    by_segment[m.segment] = &m;
  // Each claiming joint's axis, towards its first child or the end it reaches.
  std::vector<Claim> claims(static_cast<size_t>(n_joints));
  for (const HumanoidJoint& hj : loa1Joints()) {
    const auto it = index.find(hj.name);
    if (it == index.end() || blend_parent[static_cast<size_t>(it->second)] < 0)
      continue;
    const Vec3 c = out.joints[static_cast<size_t>(it->second)].centre;
    Vec3 end;
    if (hj.name.ends_with("_wrist")) {
      end = frame.toHumanoid(body.joints.at(hj.name.substr(0, 2) + "fingertip"));
    } else if (hj.name.ends_with("_ankle")) {
      end = {c.x(), 0.0, c.z()};  // the sole on the floor
    } else if (hj.name == "skullbase") {
      end = frame.toHumanoid(body.joints.at("head_top"));
    } else {
      const auto child = std::find_if(out.joints.begin(), out.joints.end(),
                                      [&](const SkinJoint& s) { return s.parent == it->second; });
      if (child == out.joints.end())
        throw std::invalid_argument("skinning: joint " + hj.name + " has no child to aim at");
      end = child->centre;
    }
    const double length = (end - c).norm();
    Claim& claim = claims[static_cast<size_t>(it->second)];
    claim.centre = c;
    claim.axis = (end - c) / length;
    // The limb's radii next to the joint: its own patch's vertices in the first quarter of
    // the bone (or its first ring when none lies there).
    std::vector<double> radii;
    const auto mesh = by_segment.find(hj.segment);
    if (mesh != by_segment.end()) {
      for (const Vec3& p : mesh->second->vertices) {
        const double t = (p - c).dot(claim.axis);
        if (t >= 0 && t <= 0.25 * length)
          radii.push_back((p - c - t * claim.axis).norm());
      }
      if (radii.size() < 8) {
        radii.clear();
        for (int k = 0; k <= mesh->second->ring_size; ++k) {
          const Vec3 q = mesh->second->vertices[static_cast<size_t>(k)] - c;
          radii.push_back((q - q.dot(claim.axis) * claim.axis).norm());
        }
      }
    }
    if (radii.empty())
      radii.push_back(0.1 * length);
    std::nth_element(radii.begin(), radii.begin() + static_cast<long>(radii.size() / 2),
                     radii.end());
    claim.half_width = std::max(radii[radii.size() / 2], 0.01);
    claim.gate = 1.25 * std::max(*std::max_element(radii.begin(), radii.end()), 0.01);
  }

  std::map<std::string, cv::Rect> placed;  // each texture in the atlas, without its border
  out.atlas = packAtlas(textures, placed);
  for (const SegmentTexture& t : textures) {
    if (!by_segment.contains(t.segment))
      throw std::invalid_argument("skinning: a texture for \"" + t.segment +
                                  "\", which has no mesh");
  }

  std::vector<double> w(static_cast<size_t>(n_joints)), c;
  for (const Mesh& m : meshes) {
    const auto own = index.find(m.joint);
    if (own == index.end())
      throw std::invalid_argument("skinning: segment " + m.segment + " hangs from \"" + m.joint +
                                  "\", which the humanoid has not");
    const int j = own->second;
    const int offset = static_cast<int>(out.vertices.size());
    const auto place = placed.find(m.segment);
    for (size_t v = 0; v < m.vertices.size(); ++v) {
      const Vec3& p = m.vertices[v];
      std::fill(w.begin(), w.end(), 0.0);
      double mass = 1;
      if (const int parent = blend_parent[static_cast<size_t>(j)]; parent >= 0) {
        mass = claims[static_cast<size_t>(j)](p);
        w[static_cast<size_t>(parent)] += 1 - mass;
      }
      const std::vector<int>& kids = blend_children[static_cast<size_t>(j)];
      c.resize(kids.size());
      for (size_t k = 0; k < kids.size(); ++k)
        c[k] = claims[static_cast<size_t>(kids[k])](p);
      double passed = 0;
      for (size_t k = 0; k < kids.size(); ++k) {
        double alone = c[k];
        for (size_t s = 0; s < kids.size(); ++s)
          alone *= s == k ? 1.0 : 1.0 - c[s];
        w[static_cast<size_t>(kids[k])] += mass * alone;
        passed += alone;
      }
      w[static_cast<size_t>(j)] += mass * (1 - passed);
      std::array<uint8_t, 4> influence{};
      std::array<float, 4> weight{};
      fourLargest(w, influence, weight);
      out.influence.push_back(influence);
      out.weight.push_back(weight);
      out.vertices.push_back(p);
      out.normals.push_back(m.normals[v]);
      if (place != placed.end()) {
        const cv::Rect& r = place->second;
        const Vec2& uv = m.uv[v];
        out.uv.emplace_back((r.x + uv.x() * r.width) / out.atlas.cols,
                            (r.y + (1 - uv.y()) * r.height) / out.atlas.rows);
      }
    }
    for (const Eigen::Vector3i& t : m.triangles)
      out.triangles.emplace_back(t.array() + offset);
  }
  if (!textures.empty() && out.uv.size() != out.vertices.size())
    throw std::invalid_argument("skinning: textures were given for some of the meshes only");
  weldSeams(out);
  return out;
}

std::vector<Vec3> poseSkinnedMesh(const SkinnedMesh& mesh,
                                  const std::map<std::string, Eigen::Quaterniond>& rotations) {
  std::vector<Eigen::Affine3d> world(mesh.joints.size());
  for (size_t j = 0; j < mesh.joints.size(); ++j) {
    const SkinJoint& joint = mesh.joints[j];
    const auto r = rotations.find(joint.name);
    const Eigen::Quaterniond q = r == rotations.end() ? Eigen::Quaterniond::Identity() : r->second;
    const Eigen::Affine3d local =
        Eigen::Translation3d(joint.centre) * q * Eigen::Translation3d(-joint.centre);
    world[j] = joint.parent < 0 ? local : world[static_cast<size_t>(joint.parent)] * local;
  }
  std::vector<Vec3> posed(mesh.vertices.size(), Vec3::Zero());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    for (size_t s = 0; s < 4; ++s) {
      if (mesh.weight[v][s] > 0)
        posed[v] += mesh.weight[v][s] * (world[mesh.influence[v][s]] * mesh.vertices[v]);
    }
  }
  return posed;
}

}  // namespace bodybooth::exporter
