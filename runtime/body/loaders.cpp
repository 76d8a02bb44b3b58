#include "runtime/body/loaders.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include "runtime/body/estimate.h"

namespace drape::runtime {
namespace {

using Vec3 = Eigen::Vector3d;
using Mat4 = Eigen::Matrix4d;
namespace fs = std::filesystem;

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// What a file gives before units, axes and landmarks.
struct RawBody {
  TriMesh mesh;                        // collision meshes only, file units
  std::vector<Vec3> all_vertices;      // OBJ: every vertex in file order (for .mhskel)
  std::map<std::string, Vec3> joints;  // file joint names -> positions (file units)
  std::vector<std::string> mesh_names, skipped;
};

// Meshes that are not skin: eyes, brows, lashes, teeth, hair, helpers.
bool looks_like_accessory(const std::string& name) {
  std::string n = lower(name);
  for (const char* w : {"eye", "brow", "lash", "teeth", "tooth", "tongue", "hair", "helper", "joint-"})
    if (n.find(w) != std::string::npos) return true;
  return false;
}

// ---- glTF ------------------------------------------------------------------

Mat4 node_local(const tinygltf::Node& n) {
  Mat4 m = Mat4::Identity();
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = n.matrix[i];
    return m;
  }
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3) a.translate(Vec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    a.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized());
  if (n.scale.size() == 3) a.scale(Vec3(n.scale[0], n.scale[1], n.scale[2]));
  return a.matrix();
}

// Reads accessor element `i`, component `c` as a double (normalised
// integers mapped to [0, 1]).
struct AccessorReader {
  const tinygltf::Model& model;
  const tinygltf::Accessor& acc;
  const unsigned char* base = nullptr;
  size_t stride = 0;
  int comps = 1;
  bool ok = false;
  AccessorReader(const tinygltf::Model& m, int index) : model(m), acc(m.accessors.at(index)) {
    if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(m.bufferViews.size())) return;
    const auto& view = m.bufferViews[acc.bufferView];
    if (view.buffer < 0 || view.buffer >= static_cast<int>(m.buffers.size())) return;
    const auto& buf = m.buffers[view.buffer];
    comps = tinygltf::GetNumComponentsInType(acc.type);
    int csize = tinygltf::GetComponentSizeInBytes(acc.componentType);
    if (comps <= 0 || csize <= 0) return;
    stride = view.byteStride ? view.byteStride : static_cast<size_t>(comps * csize);
    size_t start = view.byteOffset + acc.byteOffset;
    size_t need = acc.count ? start + (acc.count - 1) * stride + comps * csize : start;
    if (need > buf.data.size() || view.byteOffset + view.byteLength > buf.data.size()) return;
    base = buf.data.data() + start;
    ok = true;
  }
  double get(size_t i, int c) const {
    const unsigned char* p = base + i * stride;
    switch (acc.componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: {
        float f;
        std::memcpy(&f, p + 4 * c, 4);
        return f;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return acc.normalized ? p[c] / 255.0 : p[c];
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        std::uint16_t v;
        std::memcpy(&v, p + 2 * c, 2);
        return acc.normalized ? v / 65535.0 : v;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        std::uint32_t v;
        std::memcpy(&v, p + 4 * c, 4);
        return v;
      }
      default: return 0;
    }
  }
};

bool read_gltf(const std::string& path, const std::vector<std::string>& collide, RawBody* raw,
               std::string* error) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  // Textures are not needed for a body; don't decode them.
  loader.SetImageLoader(
      [](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
         void*) { return true; },
      nullptr);
  std::string err, warn;
  bool binary = lower(fs::path(path).extension().string()) == ".glb";
  bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                   : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) {
    *error = fmt::format("{}: not a readable glTF file ({}); re-export it as glTF 2.0", path,
                         err.empty() ? "unknown reason" : err.substr(0, 200));
    return false;
  }
  // World transforms of every node (rest pose).
  std::vector<Mat4> world(model.nodes.size(), Mat4::Identity());
  std::vector<int> parent(model.nodes.size(), -1);
  for (size_t i = 0; i < model.nodes.size(); ++i)
    for (int c : model.nodes[i].children)
      if (c >= 0 && c < static_cast<int>(model.nodes.size())) parent[c] = static_cast<int>(i);
  std::vector<char> done(model.nodes.size(), 0);
  std::function<void(int)> resolve = [&](int i) {
    if (done[i]) return;
    done[i] = 1;  // guards against cycles in a broken file
    Mat4 local = node_local(model.nodes[i]);
    if (parent[i] >= 0) {
      resolve(parent[i]);
      world[i] = world[parent[i]] * local;
    } else {
      world[i] = local;
    }
  };
  for (size_t i = 0; i < model.nodes.size(); ++i) resolve(static_cast<int>(i));

  for (size_t ni = 0; ni < model.nodes.size(); ++ni) {
    const auto& node = model.nodes[ni];
    if (node.mesh < 0 || node.mesh >= static_cast<int>(model.meshes.size())) continue;
    const auto& mesh = model.meshes[node.mesh];
    std::string name = mesh.name.empty() ? node.name : mesh.name;
    bool wanted = collide.empty() ? !looks_like_accessory(name) && !looks_like_accessory(node.name)
                                  : std::find(collide.begin(), collide.end(), name) != collide.end();
    if (!wanted) {
      raw->skipped.push_back(name);
      continue;
    }
    raw->mesh_names.push_back(name);
    // Skinning matrices in the bind pose: world(joint) · inverseBind.
    std::vector<Mat4> skin_mats;
    if (node.skin >= 0 && node.skin < static_cast<int>(model.skins.size())) {
      const auto& skin = model.skins[node.skin];
      skin_mats.assign(skin.joints.size(), Mat4::Identity());
      std::unique_ptr<AccessorReader> ibm;
      if (skin.inverseBindMatrices >= 0) ibm = std::make_unique<AccessorReader>(model, skin.inverseBindMatrices);
      for (size_t j = 0; j < skin.joints.size(); ++j) {
        Mat4 inv = Mat4::Identity();
        if (ibm && ibm->ok && j < ibm->acc.count)
          for (int c = 0; c < 16; ++c) inv(c % 4, c / 4) = ibm->get(j, c);
        int jn = skin.joints[j];
        if (jn >= 0 && jn < static_cast<int>(world.size())) skin_mats[j] = world[jn] * inv;
      }
    }
    for (const auto& prim : mesh.primitives) {
      if (prim.mode != -1 && prim.mode != TINYGLTF_MODE_TRIANGLES) continue;
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end()) continue;
      AccessorReader pos(model, pos_it->second);
      if (!pos.ok) {
        *error = fmt::format("{}: the mesh `{}` points outside its buffer (a truncated file?); re-export it",
                             path, name);
        return false;
      }
      std::unique_ptr<AccessorReader> jr, wr;
      auto j_it = prim.attributes.find("JOINTS_0"), w_it = prim.attributes.find("WEIGHTS_0");
      if (!skin_mats.empty() && j_it != prim.attributes.end() && w_it != prim.attributes.end()) {
        jr = std::make_unique<AccessorReader>(model, j_it->second);
        wr = std::make_unique<AccessorReader>(model, w_it->second);
        if (!jr->ok || !wr->ok) jr.reset(), wr.reset();
      }
      const int base = static_cast<int>(raw->mesh.vertices.size());
      for (size_t i = 0; i < pos.acc.count; ++i) {
        Eigen::Vector4d v(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1.0);
        Eigen::Vector4d out;
        if (jr && i < jr->acc.count && i < wr->acc.count) {
          Mat4 m = Mat4::Zero();
          double wsum = 0;
          for (int c = 0; c < 4; ++c) {
            double w = wr->get(i, c);
            int j = static_cast<int>(jr->get(i, c));
            if (w <= 0 || j < 0 || j >= static_cast<int>(skin_mats.size())) continue;
            m += w * skin_mats[j];
            wsum += w;
          }
          out = wsum > 0 ? Eigen::Vector4d(m * v / wsum) : Eigen::Vector4d(world[ni] * v);
        } else {
          out = world[ni] * v;
        }
        raw->mesh.vertices.push_back(out.head<3>());
      }
      const int n = static_cast<int>(pos.acc.count);
      auto add = [&](int a, int b, int c) {
        if (a < 0 || b < 0 || c < 0 || a >= n || b >= n || c >= n) return false;
        raw->mesh.triangles.push_back({base + a, base + b, base + c});
        return true;
      };
      if (prim.indices >= 0) {
        AccessorReader idx(model, prim.indices);
        if (!idx.ok) {
          *error = fmt::format("{}: the mesh `{}` indices point outside the buffer (a truncated file?)", path, name);
          return false;
        }
        for (size_t i = 0; i + 2 < idx.acc.count; i += 3)
          if (!add(static_cast<int>(idx.get(i, 0)), static_cast<int>(idx.get(i + 1, 0)),
                   static_cast<int>(idx.get(i + 2, 0)))) {
            *error = fmt::format("{}: the mesh `{}` has a triangle index out of range", path, name);
            return false;
          }
      } else {
        for (int i = 0; i + 2 < n; i += 3) add(i, i + 1, i + 2);
      }
    }
  }
  // Skin joints in the rest pose.
  for (const auto& skin : model.skins)
    for (int jn : skin.joints)
      if (jn >= 0 && jn < static_cast<int>(model.nodes.size()))
        raw->joints[model.nodes[jn].name] = world[jn].block<3, 1>(0, 3);
  return true;
}

// ---- OBJ -------------------------------------------------------------------

bool read_obj(const std::string& path, const std::vector<std::string>& collide, RawBody* raw,
              std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = fmt::format("{}: cannot open the body file", path);
    return false;
  }
  std::vector<Vec3> v;
  struct Face {
    std::vector<int> idx;
    int group;
  };
  std::vector<Face> faces;
  std::vector<std::string> groups = {"default"};
  int group = 0;
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.size() < 2) continue;
    if (line[0] == 'v' && line[1] == ' ') {
      std::istringstream ss(line.substr(2));
      double x, y, z;
      if (!(ss >> x >> y >> z)) {
        *error = fmt::format("{}:{}: a vertex needs three numbers", path, line_no);
        return false;
      }
      v.emplace_back(x, y, z);
    } else if (line[0] == 'f' && line[1] == ' ') {
      std::istringstream ss(line.substr(2));
      std::string tok;
      Face f{{}, group};
      while (ss >> tok) {
        int i = std::atoi(tok.c_str());
        if (i < 0) i = static_cast<int>(v.size()) + i + 1;
        f.idx.push_back(i - 1);
      }
      faces.push_back(std::move(f));
    } else if ((line[0] == 'g' || line[0] == 'o') && line[1] == ' ') {
      std::string name = line.substr(2);
      while (!name.empty() && std::isspace(static_cast<unsigned char>(name.back()))) name.pop_back();
      auto it = std::find(groups.begin(), groups.end(), name);
      group = static_cast<int>(it - groups.begin());
      if (it == groups.end()) groups.push_back(name);
    }
  }
  if (faces.empty()) {
    *error = fmt::format("{}: the OBJ has no faces (only {} vertices); a body needs a surface mesh", path, v.size());
    return false;
  }
  // Which groups collide: the sidecar's list, else `body` when there is one
  // (MakeHuman), else everything that is not an accessory.
  std::vector<char> keep(groups.size(), 0);
  bool has_body = std::find(groups.begin(), groups.end(), "body") != groups.end();
  for (size_t g = 0; g < groups.size(); ++g) {
    if (!collide.empty()) keep[g] = std::find(collide.begin(), collide.end(), groups[g]) != collide.end();
    else if (has_body) keep[g] = groups[g] == "body";
    else keep[g] = !looks_like_accessory(groups[g]);
    (keep[g] ? raw->mesh_names : raw->skipped).push_back(groups[g]);
  }
  std::vector<int> remap(v.size(), -1);
  for (const auto& f : faces) {
    if (!keep[f.group] || f.idx.size() < 3) continue;
    for (int i : f.idx)
      if (i < 0 || i >= static_cast<int>(v.size())) {
        *error = fmt::format("{}: a face refers to vertex {} but there are {} vertices", path, i + 1, v.size());
        return false;
      }
    for (int i : f.idx)
      if (remap[i] < 0) {
        remap[i] = static_cast<int>(raw->mesh.vertices.size());
        raw->mesh.vertices.push_back(v[i]);
      }
    for (size_t k = 1; k + 1 < f.idx.size(); ++k)
      raw->mesh.triangles.push_back({remap[f.idx[0]], remap[f.idx[k]], remap[f.idx[k + 1]]});
  }
  raw->all_vertices = std::move(v);
  return true;
}

// ---- Skeletons -------------------------------------------------------------

struct Scheme {
  const char* name;
  std::vector<std::pair<const char*, const char*>> map;  // canonical <- file joint
};

const std::vector<Scheme>& schemes() {
  static const std::vector<Scheme> list = {
      {"Khronos sample (arm_joint_L_1 ...)",
       {{"pelvis", "torso_joint_1"}, {"spine", "torso_joint_2"}, {"chest", "torso_joint_3"},
        {"neck", "neck_joint_1"}, {"head", "neck_joint_2"},
        {"shoulder.left", "arm_joint_L_1"}, {"elbow.left", "arm_joint_L_2"}, {"wrist.left", "arm_joint_L_3"},
        {"shoulder.right", "arm_joint_R_1"}, {"elbow.right", "arm_joint_R_2"}, {"wrist.right", "arm_joint_R_3"},
        {"hip.left", "leg_joint_L_1"}, {"knee.left", "leg_joint_L_2"}, {"ankle.left", "leg_joint_L_3"},
        {"toe.left", "leg_joint_L_5"}, {"hip.right", "leg_joint_R_1"}, {"knee.right", "leg_joint_R_2"},
        {"ankle.right", "leg_joint_R_3"}, {"toe.right", "leg_joint_R_5"}}},
      {"CesiumMan (Skeleton_arm_joint_L__4_ ...)",
       {{"pelvis", "Skeleton_torso_joint_1"}, {"spine", "Skeleton_torso_joint_2"}, {"chest", "torso_joint_3"},
        {"neck", "Skeleton_neck_joint_1"}, {"head", "Skeleton_neck_joint_2"},
        {"shoulder.left", "Skeleton_arm_joint_L__4_"}, {"elbow.left", "Skeleton_arm_joint_L__3_"},
        {"wrist.left", "Skeleton_arm_joint_L__2_"}, {"shoulder.right", "Skeleton_arm_joint_R"},
        {"elbow.right", "Skeleton_arm_joint_R__2_"}, {"wrist.right", "Skeleton_arm_joint_R__3_"},
        {"hip.left", "leg_joint_L_1"}, {"knee.left", "leg_joint_L_2"}, {"ankle.left", "leg_joint_L_3"},
        {"toe.left", "leg_joint_L_5"}, {"hip.right", "leg_joint_R_1"}, {"knee.right", "leg_joint_R_2"},
        {"ankle.right", "leg_joint_R_3"}, {"toe.right", "leg_joint_R_5"}}},
      {"Unreal (upperarm_l ...)",
       {{"pelvis", "pelvis"}, {"spine", "spine_02"}, {"chest", "spine_03"}, {"neck", "neck_01"}, {"head", "head"},
        {"shoulder.left", "upperarm_l"}, {"elbow.left", "lowerarm_l"}, {"wrist.left", "hand_l"},
        {"shoulder.right", "upperarm_r"}, {"elbow.right", "lowerarm_r"}, {"wrist.right", "hand_r"},
        {"hip.left", "thigh_l"}, {"knee.left", "calf_l"}, {"ankle.left", "foot_l"}, {"toe.left", "ball_l"},
        {"hip.right", "thigh_r"}, {"knee.right", "calf_r"}, {"ankle.right", "foot_r"}, {"toe.right", "ball_r"}}},
      {"MakeHuman (upperarm01.L ...)",
       {{"spine", "spine03"}, {"chest", "spine01"}, {"neck", "neck02"}, {"head", "head"},
        {"shoulder.left", "upperarm01.L"}, {"elbow.left", "lowerarm01.L"}, {"wrist.left", "wrist.L"},
        {"shoulder.right", "upperarm01.R"}, {"elbow.right", "lowerarm01.R"}, {"wrist.right", "wrist.R"},
        {"hip.left", "upperleg01.L"}, {"knee.left", "lowerleg01.L"}, {"ankle.left", "foot.L"},
        {"toe.left", "toe1-1.L"}, {"hip.right", "upperleg01.R"}, {"knee.right", "lowerleg01.R"},
        {"ankle.right", "foot.R"}, {"toe.right", "toe1-1.R"}}},
      {"Mixamo (LeftArm ...)",
       {{"pelvis", "Hips"}, {"spine", "Spine1"}, {"chest", "Spine2"}, {"neck", "Neck"}, {"head", "Head"},
        {"shoulder.left", "LeftArm"}, {"elbow.left", "LeftForeArm"}, {"wrist.left", "LeftHand"},
        {"shoulder.right", "RightArm"}, {"elbow.right", "RightForeArm"}, {"wrist.right", "RightHand"},
        {"hip.left", "LeftUpLeg"}, {"knee.left", "LeftLeg"}, {"ankle.left", "LeftFoot"}, {"toe.left", "LeftToeBase"},
        {"hip.right", "RightUpLeg"}, {"knee.right", "RightLeg"}, {"ankle.right", "RightFoot"},
        {"toe.right", "RightToeBase"}}},
  };
  return list;
}

// Looks a file joint up by name, case-insensitively and ignoring a
// `mixamorig:`-style prefix.
const Vec3* find_joint(const std::map<std::string, Vec3>& joints, const std::string& want) {
  std::string w = lower(want);
  for (const auto& [name, p] : joints) {
    std::string n = lower(name);
    auto colon = n.rfind(':');
    if (colon != std::string::npos) n = n.substr(colon + 1);
    if (n == w) return &p;
  }
  return nullptr;
}

const char* kRequired[] = {"neck", "head", "shoulder.left", "shoulder.right", "elbow.left", "elbow.right",
                           "wrist.left", "wrist.right", "hip.left", "hip.right", "knee.left", "knee.right",
                           "ankle.left", "ankle.right"};

// The best scheme that maps every required joint; "" when none does.
std::string map_skeleton(const std::map<std::string, Vec3>& file, JointMap* out) {
  for (const auto& s : schemes()) {
    JointMap m;
    for (const auto& [canon, name] : s.map)
      if (const Vec3* p = find_joint(file, name)) m[canon] = *p;
    bool complete = true;
    for (const char* r : kRequired) complete = complete && m.count(r);
    if (complete) {
      *out = m;
      return s.name;
    }
  }
  return "";
}

// A MakeHuman .mhskel: joint positions are the means of listed vertices.
bool read_mhskel(const std::string& path, const std::vector<Vec3>& verts, std::map<std::string, Vec3>* joints,
                 std::string* error) {
  std::ifstream in(path);
  if (!in) {
    *error = fmt::format("{}: cannot open the skeleton file", path);
    return false;
  }
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("joints") || !j.contains("bones")) {
    *error = fmt::format("{}: not a MakeHuman .mhskel (JSON with `joints` and `bones`)", path);
    return false;
  }
  auto joint_pos = [&](const std::string& jn, Vec3* p) {
    if (!j["joints"].contains(jn)) return false;
    Vec3 s = Vec3::Zero();
    int n = 0;
    for (const auto& idx : j["joints"][jn]) {
      int i = idx.get<int>();
      if (i < 0 || i >= static_cast<int>(verts.size())) return false;
      s += verts[i];
      ++n;
    }
    if (n == 0) return false;
    *p = s / n;
    return true;
  };
  for (const auto& [bone, b] : j["bones"].items()) {
    Vec3 head, tail;
    if (!b.contains("head") || !joint_pos(b["head"].get<std::string>(), &head)) continue;
    (*joints)[bone] = head;
    // The skull: its centre, half-way up the head bone.
    if (bone == "head" && b.contains("tail") && joint_pos(b["tail"].get<std::string>(), &tail))
      (*joints)[bone] = 0.5 * (head + tail);
  }
  if (joints->empty()) {
    *error = fmt::format("{}: its joints refer to vertices the mesh does not have; is it for this mesh?", path);
    return false;
  }
  return true;
}

struct Sidecar {
  bool present = false;
  std::vector<std::string> collide;
  std::map<std::string, std::string> joint_names;  // canonical -> file joint
  std::map<std::string, Vec3> joint_positions;     // canonical -> file coords
  std::map<std::string, Vec3> landmarks;           // name -> file coords
  std::string skeleton;
  double scale = 0;
  std::string up;
};

bool read_sidecar(const std::string& body_path, Sidecar* sc, std::string* error) {
  fs::path p(body_path);
  fs::path side = p.parent_path() / (p.stem().string() + ".landmarks.json");
  if (!fs::exists(side)) return true;
  std::ifstream in(side);
  nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    *error = fmt::format("{}: not valid JSON", side.string());
    return false;
  }
  sc->present = true;
  auto vec = [&](const nlohmann::json& a, Vec3* v) {
    if (!a.is_array() || a.size() != 3) return false;
    for (int k = 0; k < 3; ++k) {
      if (!a[k].is_number()) return false;
      (*v)[k] = a[k].get<double>();
    }
    return true;
  };
  try {
    if (j.contains("collide"))
      for (const auto& n : j["collide"]) sc->collide.push_back(n.get<std::string>());
    if (j.contains("joints"))
      for (const auto& [k, v] : j["joints"].items()) {
        if (v.is_string()) {
          sc->joint_names[k] = v.get<std::string>();
        } else {
          Vec3 q;
          if (!vec(v, &q)) throw std::runtime_error("joint `" + k + "` must be a joint name or [x, y, z]");
          sc->joint_positions[k] = q;
        }
      }
    if (j.contains("landmarks"))
      for (const auto& [k, v] : j["landmarks"].items()) {
        Vec3 q;
        if (!vec(v, &q)) throw std::runtime_error("landmark `" + k + "` must be [x, y, z]");
        sc->landmarks[k] = q;
      }
    if (j.contains("skeleton")) sc->skeleton = (p.parent_path() / j["skeleton"].get<std::string>()).string();
    if (j.contains("scale")) sc->scale = j["scale"].get<double>();
    if (j.contains("up")) sc->up = lower(j["up"].get<std::string>());
  } catch (const std::exception& e) {
    *error = fmt::format("{}: {}", side.string(), e.what());
    return false;
  }
  return true;
}

}  // namespace

std::unique_ptr<Body> load_body(const std::string& spec_path, const std::map<std::string, double>& params,
                                std::string* error) {
  // `FILE#skeleton=SKEL` names a skeleton file beside the body.
  std::string path = spec_path, skeleton_path;
  if (auto hash = spec_path.find("#skeleton="); hash != std::string::npos) {
    path = spec_path.substr(0, hash);
    skeleton_path = spec_path.substr(hash + 10);
  }
  for (const auto& [k, v] : params)
    if (k != "scale" && k != "up_z" && k != "up_y") {
      *error = fmt::format("{}: a body file takes the parameters scale, up_z, up_y; not `{}`", path, k);
      return nullptr;
    }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    *error = fmt::format("{}: no such body file", path);
    return nullptr;
  }
  Sidecar sc;
  if (!read_sidecar(path, &sc, error)) return nullptr;
  if (skeleton_path.empty()) skeleton_path = sc.skeleton;
  RawBody raw;
  std::string ext = lower(fs::path(path).extension().string());
  bool gltf = ext == ".glb" || ext == ".gltf";
  if (gltf) {
    if (!read_gltf(path, sc.collide, &raw, error)) return nullptr;
  } else if (ext == ".obj") {
    if (!read_obj(path, sc.collide, &raw, error)) return nullptr;
  } else {
    *error = fmt::format("{}: unknown body format `{}`; give a .glb, .gltf or .obj", path, ext);
    return nullptr;
  }
  if (raw.mesh.triangles.empty()) {
    *error = fmt::format("{}: no triangles to collide with{}; name the skin mesh in a sidecar {}.landmarks.json "
                         "(\"collide\": [...])",
                         path, raw.skipped.empty() ? "" : " (skipped: " + fmt::format("{}", fmt::join(raw.skipped, ", ")) + ")",
                         fs::path(path).stem().string());
    return nullptr;
  }

  // File frame -> body frame: up axis, then units, then feet on the ground.
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& v : raw.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  Vec3 ext3 = hi - lo;
  bool z_up = false;
  if (params.count("up_z") && params.at("up_z") != 0) z_up = true;
  else if (params.count("up_y") && params.at("up_y") != 0) z_up = false;
  else if (sc.up == "z") z_up = true;
  else if (sc.up.empty() && ext3.z() > 1.5 * ext3.y() && ext3.z() > 0.8 * ext3.x()) z_up = true;
  auto to_y_up = [z_up](const Vec3& v) { return z_up ? Vec3(v.x(), v.z(), -v.y()) : v; };
  double height_units = z_up ? ext3.z() : ext3.y();
  double scale = 1.0;
  std::string unit_note = "metres";
  if (params.count("scale")) scale = params.at("scale"), unit_note = fmt::format("scale {:g} given", scale);
  else if (sc.scale > 0) scale = sc.scale, unit_note = fmt::format("scale {:g} from the sidecar", scale);
  else if (!gltf) {
    // OBJ has no units: pick the one that makes a person-sized body.
    const std::pair<double, const char*> units[] = {{1.0, "metres"}, {0.1, "decimetres"}, {0.01, "centimetres"},
                                                    {0.001, "millimetres"}};
    bool found = false;
    for (const auto& [s, name] : units)
      if (height_units * s >= 0.4 && height_units * s <= 2.6) {
        scale = s, unit_note = name, found = true;
        break;
      }
    if (!found) {
      *error = fmt::format("{}: the mesh is {:g} units tall and no unit (m, dm, cm, mm) makes that a person; "
                           "give the scale to metres",
                           path, height_units);
      return nullptr;
    }
  }
  double height = height_units * scale;
  if (!(height >= 0.4 && height <= 2.6)) {
    *error = fmt::format("{}: the body is {:.3g} m tall ({}); a person is 0.4 to 2.6 m: give the scale to metres "
                         "(or up_z if it lies on its back)",
                         path, height, unit_note);
    return nullptr;
  }
  double ground = std::numeric_limits<double>::infinity();
  for (const auto& v : raw.mesh.vertices) ground = std::min(ground, to_y_up(v).y() * scale);
  auto to_body = [&](const Vec3& v) {
    Vec3 q = to_y_up(v) * scale;
    q.y() -= ground;
    return q;
  };

  BodyParts parts;
  for (const auto& v : raw.mesh.vertices) parts.mesh.vertices.push_back(to_body(v));
  parts.mesh.triangles = raw.mesh.triangles;
  // Seams closed: the same place given twice (as glTF does wherever UVs
  // change) is one vertex, or cross-sections fall apart at the seams.
  const int welded = weld_vertices(&parts.mesh);
  parts.human = true;

  // Skeleton: sidecar joints, then a .mhskel, then the file's own joints by
  // scheme; else estimate from the shape.
  std::string skeleton_note;
  std::map<std::string, Vec3> file_joints = raw.joints;
  if (!skeleton_path.empty()) {
    file_joints.clear();
    if (!read_mhskel(skeleton_path, raw.all_vertices.empty() ? raw.mesh.vertices : raw.all_vertices,
                     &file_joints, error))
      return nullptr;
    skeleton_note = "skeleton from " + fs::path(skeleton_path).filename().string();
  }
  JointMap joints;
  std::string scheme = map_skeleton(file_joints, &joints);
  if (!scheme.empty() && skeleton_note.empty()) skeleton_note = "skeleton from the skin, " + scheme + " names";
  for (const auto& [canon, name] : sc.joint_names) {
    const Vec3* p = find_joint(file_joints, name);
    if (!p) {
      *error = fmt::format("{}: the sidecar maps `{}` to joint `{}`, which the file does not have", path, canon, name);
      return nullptr;
    }
    joints[canon] = *p;
  }
  for (const auto& [canon, p] : sc.joint_positions) joints[canon] = p;
  if (!sc.joint_names.empty() || !sc.joint_positions.empty()) skeleton_note = "skeleton from the sidecar";
  for (auto& [name, p] : joints) p = to_body(p);
  bool complete = true;
  for (const char* r : kRequired) complete = complete && joints.count(r);
  if (!complete) {
    std::string why;
    JointMap estimated;
    if (!estimate_skeleton(parts.mesh, &estimated, &why)) {
      *error = fmt::format("{}: {}; cannot find its landmarks. Give a sidecar {}.landmarks.json with "
                           "\"joints\" (canonical name -> file joint or [x, y, z]), see docs/bodies.md",
                           path, why, fs::path(path).stem().string());
      return nullptr;
    }
    for (const auto& [n, p] : estimated)
      if (!joints.count(n)) joints[n] = p;
    parts.warnings.push_back(fmt::format(
        "{}: no skeleton{}; landmarks were estimated from the shape (give --skeleton or a sidecar "
        "{}.landmarks.json for exact joints)",
        path, file_joints.empty() ? "" : " with known joint names", fs::path(path).stem().string()));
    skeleton_note = "skeleton estimated from the shape";
  }
  parts.joints = joints;
  for (const auto& [name, p] : sc.landmarks) {
    Landmark lm;
    lm.point = to_body(p);
    parts.landmarks[name] = lm;  // projected onto the surface below
  }
  parts.description = fmt::format("{} ({}, {} triangles{}, {}; {:.2f} m, {})", fs::path(path).filename().string(),
                                  fmt::join(raw.mesh_names, ", "), parts.mesh.triangles.size(),
                                  welded > 0 ? fmt::format(", {} seam vertices welded", welded) : std::string(),
                                  skeleton_note, height, unit_note);
  std::string why;
  auto body = Body::create(std::move(parts), &why);
  if (!body) {
    *error = fmt::format("{}: {}; give a sidecar {}.landmarks.json with its joints", path, why,
                         fs::path(path).stem().string());
    return nullptr;
  }
  return body;
}

}  // namespace drape::runtime
