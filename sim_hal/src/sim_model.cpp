#include "stride/sim/sim_model.hpp"

#include <unistd.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace stride::sim {
namespace {

constexpr const char* kFloorName = "stride_sim_floor";
constexpr const char* kVfsModelName = "stride_sim_model.xml";

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

// Compiles `xml` (MJCF text) from an in-memory file, so nothing is written to disk.
ModelPtr compile_mjcf_text(const std::string& xml) {
  // mjVFS is a few MB of fixed arrays: on the heap.
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), kVfsModelName, static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo VFS: cannot create the model file");
  }
  const int idx = mj_findFileVFS(vfs.get(), kVfsModelName);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char err[1024] = {};
  ModelPtr m(mj_loadXML(kVfsModelName, vfs.get(), err, sizeof err));
  if (!m) {
    mj_freeLastXML();
    throw std::runtime_error(std::string("MuJoCo cannot compile the model with a floor: ") + err);
  }
  return m;
}

// The URDF compiled as MuJoCo sees it, saved back to MJCF text.
std::string urdf_to_mjcf(const std::string& urdf_path, ModelPtr& urdf_model) {
  char err[1024] = {};
  urdf_model.reset(mj_loadXML(urdf_path.c_str(), nullptr, err, sizeof err));
  if (!urdf_model) {
    mj_freeLastXML();
    throw std::runtime_error("MuJoCo cannot load '" + urdf_path + "': " + err);
  }
  // mj_saveLastXML writes to a file only; a private temporary file, removed at once.
  const char* tmpdir = std::getenv("TMPDIR");
  std::string tmpl = std::string(tmpdir && *tmpdir ? tmpdir : "/tmp") + "/stride-sim-XXXXXX";
  const int fd = mkstemp(tmpl.data());
  if (fd < 0) throw std::runtime_error("cannot create a temporary file for the MJCF round trip");
  close(fd);
  const std::string tmp_path = tmpl;
  const int ok = mj_saveLastXML(tmp_path.c_str(), urdf_model.get(), err, sizeof err);
  std::string xml;
  try {
    if (!ok) throw std::runtime_error(std::string("mj_saveLastXML failed: ") + err);
    xml = read_file(tmp_path);
  } catch (...) {
    std::remove(tmp_path.c_str());
    mj_freeLastXML();
    throw;
  }
  std::remove(tmp_path.c_str());
  return xml;
}

std::string add_floor(const std::string& mjcf) {
  const std::string tag = "<worldbody>";
  const auto pos = mjcf.find(tag);
  if (pos == std::string::npos) throw std::runtime_error("saved MJCF has no <worldbody>");
  // An infinite plane (size 0 0): collision ignores the plane's extent.
  std::string floor = std::string("\n    <geom name=\"") + kFloorName +
                      "\" type=\"plane\" size=\"0 0 0.05\" pos=\"0 0 0\"/>";
  std::string out = mjcf;
  out.insert(pos + tag.size(), floor);
  return out;
}

// MuJoCo's URDF reader takes only <compiler>, <option> and <size> from the URDF's <mujoco>
// block, so the robot's contact exclusions would be lost; they are copied into the MJCF instead.
// "" when the block has no <contact> section. Comments are skipped so that prose cannot match.
std::string urdf_mujoco_contact_section(const std::string& urdf_text) {
  std::string text;
  text.reserve(urdf_text.size());
  for (std::size_t pos = 0; pos < urdf_text.size();) {
    const auto open = urdf_text.find("<!--", pos);
    text.append(urdf_text, pos, open == std::string::npos ? std::string::npos : open - pos);
    if (open == std::string::npos) break;
    const auto close = urdf_text.find("-->", open + 4);
    if (close == std::string::npos) throw std::runtime_error("URDF: unterminated comment");
    pos = close + 3;
  }
  const auto block = text.find("<mujoco>");
  if (block == std::string::npos) return "";
  const auto block_end = text.find("</mujoco>", block);
  if (block_end == std::string::npos) throw std::runtime_error("URDF: unterminated <mujoco>");
  const auto begin = text.find("<contact>", block);
  if (begin == std::string::npos || begin > block_end) return "";
  const std::string close_tag = "</contact>";
  const auto end = text.find(close_tag, begin);
  if (end == std::string::npos || end > block_end) {
    throw std::runtime_error("URDF: unterminated <contact> in <mujoco>");
  }
  return text.substr(begin, end + close_tag.size() - begin);
}

std::string add_contact_section(const std::string& mjcf, const std::string& section) {
  if (section.empty()) return mjcf;
  const auto pos = mjcf.rfind("</mujoco>");
  if (pos == std::string::npos) throw std::runtime_error("saved MJCF has no </mujoco>");
  std::string out = mjcf;
  out.insert(pos, "  " + section + "\n");
  return out;
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

void axis_angle_quat(const double axis[3], double angle, double q[4]) {
  mju_axisAngle2Quat(q, axis, angle);
}

}  // namespace

SimModel::SimModel(const std::string& urdf_path, const SimConfig& config,
                   const ModelMismatch& mismatch, const TerrainParams& terrain) {
  ModelPtr urdf_model;
  const std::string contact = urdf_mujoco_contact_section(read_file(urdf_path));
  const std::string mjcf =
      add_contact_section(add_floor(urdf_to_mjcf(urdf_path, urdf_model)), contact);
  ModelPtr full = compile_mjcf_text(mjcf);
  // mj_loadXML keeps the parsed model of its last call for mj_saveLastXML; nothing needs it now.
  mj_freeLastXML();
  if (full->nexclude != count_of(contact, "<exclude")) {
    throw std::runtime_error(
        "'" + urdf_path + "': " + std::to_string(count_of(contact, "<exclude")) +
        " contact exclusions in <mujoco>, MuJoCo compiled " + std::to_string(full->nexclude));
  }

  // The round trip must not have changed the robot: same bodies (by name), same masses, same
  // joints, one more geom.
  if (full->nbody != urdf_model->nbody || full->njnt != urdf_model->njnt ||
      full->ngeom != urdf_model->ngeom + 1) {
    throw std::runtime_error("MJCF round trip changed the model structure");
  }
  for (int b = 0; b < urdf_model->nbody; ++b) {
    const char* name = mj_id2name(urdf_model.get(), mjOBJ_BODY, b);
    const int fb = mj_name2id(full.get(), mjOBJ_BODY, name ? name : "");
    if (b > 0 && (fb < 0 || std::abs(full->body_mass[fb] - urdf_model->body_mass[b]) > 1e-9)) {
      throw std::runtime_error(std::string("MJCF round trip changed body '") + (name ? name : "?") +
                               "'");
    }
  }
  m_ = full.release();
  d_ = mj_makeData(m_);
  try {
    setup(urdf_path, config, mismatch, terrain);
  } catch (...) {
    // A throwing constructor runs no destructor: release MuJoCo's buffers here.
    mj_deleteData(d_);
    mj_deleteModel(m_);
    throw;
  }
}

void SimModel::setup(const std::string& urdf_path, const SimConfig& config,
                     const ModelMismatch& mismatch, const TerrainParams& terrain) {
  for (std::string_view name : kSensorBodies) (void)body_id(name);  // throws when merged away
  pelvis_ = body_id("pelvis");
  floor_geom_ = mj_name2id(m_, mjOBJ_GEOM, kFloorName);

  // Free joint of the pelvis, and every hinge by name.
  for (int j = 0; j < m_->njnt; ++j) {
    if (m_->jnt_type[j] == mjJNT_FREE) {
      if (m_->jnt_bodyid[j] != pelvis_) throw std::runtime_error("free joint is not on 'pelvis'");
      free_qpos_ = m_->jnt_qposadr[j];
      free_dof_ = m_->jnt_dofadr[j];
      continue;
    }
    if (m_->jnt_type[j] != mjJNT_HINGE) {
      throw std::runtime_error("unsupported joint type for joint '" +
                               std::string(mj_id2name(m_, mjOBJ_JOINT, j)) + "'");
    }
    SimJoint sj;
    sj.name = mj_id2name(m_, mjOBJ_JOINT, j);
    sj.jnt_id = j;
    sj.qpos_adr = m_->jnt_qposadr[j];
    sj.dof_adr = m_->jnt_dofadr[j];
    sj.child_body = m_->jnt_bodyid[j];
    sj.lower_rad = m_->jnt_range[2 * j];
    sj.upper_rad = m_->jnt_range[2 * j + 1];
    joints_.push_back(sj);
  }
  if (free_qpos_ < 0) throw std::runtime_error("the URDF has no floating joint to 'pelvis'");

  // MuJoCo drops URDF effort limits (no actuators): read them with urdfdom.
  auto urdf = urdf::parseURDFFile(urdf_path);
  if (!urdf) throw std::runtime_error("urdfdom cannot parse '" + urdf_path + "'");
  for (auto& sj : joints_) {
    auto uj = urdf->getJoint(sj.name);
    if (!uj || !uj->limits) {
      throw std::runtime_error("URDF joint '" + sj.name + "' has no <limit effort>");
    }
    sj.effort_Nm = uj->limits->effort;
  }

  urdf_mass_kg_ = mj_getTotalmass(m_);
  apply_sim_config(config);
  apply_terrain(config, terrain);
  apply_mismatch(mismatch);
  // Masses, inertias and body frames changed: recompute the derived constants.
  mj_setConst(m_, d_);
  total_mass_kg_ = mj_getTotalmass(m_);
  mj_resetData(m_, d_);
}

SimModel::~SimModel() {
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

int SimModel::body_id(std::string_view name) const {
  const int id = mj_name2id(m_, mjOBJ_BODY, std::string(name).c_str());
  if (id < 0) {
    throw std::runtime_error("MuJoCo model has no body '" + std::string(name) +
                             "' (merged by fusestatic, or not in the URDF)");
  }
  return id;
}

int SimModel::joint_index(std::string_view name) const {
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    if (joints_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

const SimJoint& SimModel::joint(std::string_view name) const {
  const int i = joint_index(name);
  if (i < 0) throw std::runtime_error("MuJoCo model has no joint '" + std::string(name) + "'");
  return joints_[static_cast<std::size_t>(i)];
}

void SimModel::apply_sim_config(const SimConfig& c) {
  m_->opt.timestep = c.timestep_s;
  m_->opt.integrator = c.integrator == "implicit" ? mjINT_IMPLICIT : mjINT_EULER;
  m_->opt.iterations = c.solver_iterations;
  for (int k = 0; k < 3; ++k) m_->opt.gravity[k] = c.gravity_mps2[k];

  for (const auto& sj : joints_) {
    const auto it = c.joints.find(sj.name);
    if (it == c.joints.end()) {
      throw std::runtime_error(c.source_path + ": joints." + sj.name +
                               " missing (every actuated joint needs its armature)");
    }
    m_->dof_armature[sj.dof_adr] = it->second.armature_kgm2;
    m_->dof_damping[sj.dof_adr] = it->second.damping_Nms_per_rad;
    m_->dof_frictionloss[sj.dof_adr] = it->second.frictionloss_Nm;
  }
  for (const auto& [name, jp] : c.joints) {
    (void)jp;
    if (joint_index(name) < 0) {
      throw std::runtime_error(c.source_path + ": joints." + name + ": no such joint in the URDF");
    }
  }
  for (int g = 0; g < m_->ngeom; ++g) {
    m_->geom_condim[g] = c.contact.condim;
  }
}

void SimModel::apply_terrain(const SimConfig& c, const TerrainParams& t) {
  // The floor wins every contact (higher priority), so its friction and softness are the
  // terrain's, whatever the robot's geoms say.
  const int g = floor_geom_;
  m_->geom_priority[g] = 1;
  m_->geom_friction[3 * g + 0] = t.friction;
  m_->geom_friction[3 * g + 1] = c.contact.friction[1];
  m_->geom_friction[3 * g + 2] = c.contact.friction[2];
  const double s = std::clamp(t.softness, 0.0, 1.0);
  for (int k = 0; k < 2; ++k) {
    m_->geom_solref[2 * g + k] = (1 - s) * c.contact.solref[k] + s * c.contact.soft_solref[k];
  }
  for (int k = 0; k < 5; ++k) {
    m_->geom_solimp[5 * g + k] = (1 - s) * c.contact.solimp[k] + s * c.contact.soft_solimp[k];
  }
  // Robot geoms: the sim.yaml contact parameters (they matter for self-contact only).
  for (int i = 0; i < m_->ngeom; ++i) {
    if (i == g) continue;
    for (int k = 0; k < 3; ++k) m_->geom_friction[3 * i + k] = c.contact.friction[k];
    for (int k = 0; k < 2; ++k) m_->geom_solref[2 * i + k] = c.contact.solref[k];
    for (int k = 0; k < 5; ++k) m_->geom_solimp[5 * i + k] = c.contact.solimp[k];
  }
}

void SimModel::apply_mismatch(const ModelMismatch& mm) {
  for (const auto& [name, scale] : mm.mass_scale) {
    const int b = mj_name2id(m_, mjOBJ_BODY, name.c_str());
    if (b <= 0) throw ModelKeyError("mismatch.mass_scale." + name, "no such body in the model");
    if (!(scale > 0.0)) throw ModelKeyError("mismatch.mass_scale." + name, "must be > 0");
    m_->body_mass[b] *= scale;
    for (int k = 0; k < 3; ++k) m_->body_inertia[3 * b + k] *= scale;
  }
  for (const auto& [name, off] : mm.com_offset_m) {
    const int b = mj_name2id(m_, mjOBJ_BODY, name.c_str());
    if (b <= 0) throw ModelKeyError("mismatch.com_offset_m." + name, "no such body in the model");
    for (int k = 0; k < 3; ++k) m_->body_ipos[3 * b + k] += off[k];
    // The compiler flagged frames that coincided with the old inertial frame so that kinematics
    // could copy instead of transform: after the shift they no longer coincide.
    m_->body_sameframe[b] = 0;
    m_->body_simple[b] = 0;
    for (int g = 0; g < m_->ngeom; ++g) {
      if (m_->geom_bodyid[g] == b && m_->geom_sameframe[g] == 2) m_->geom_sameframe[g] = 0;
    }
  }
  for (const auto& [name, offset] : mm.joint_zero_offset_rad) {
    const int ji = joint_index(name);
    if (ji < 0) {
      throw ModelKeyError("mismatch.joint_zero_offset_rad." + name, "no such joint in the model");
    }
    const SimJoint& sj = joints_[static_cast<std::size_t>(ji)];
    // Rotate the child body's frame about the joint axis (through the joint anchor a, both in the
    // child frame): X' = X · T(a) · Rot(δ) · T(−a). The encoder keeps reading q while the link
    // sits at q + δ.
    const int b = sj.child_body;
    const double* axis = m_->jnt_axis + 3 * sj.jnt_id;
    const double* a = m_->jnt_pos + 3 * sj.jnt_id;
    double rot[4];
    axis_angle_quat(axis, offset, rot);
    double ra[3];
    mju_rotVecQuat(ra, a, rot);
    double delta_child[3] = {a[0] - ra[0], a[1] - ra[1], a[2] - ra[2]};
    double delta_parent[3];
    mju_rotVecQuat(delta_parent, delta_child, m_->body_quat + 4 * b);
    for (int k = 0; k < 3; ++k) m_->body_pos[3 * b + k] += delta_parent[k];
    double q_new[4];
    mju_mulQuat(q_new, m_->body_quat + 4 * b, rot);
    mju_normalize4(q_new);
    mju_copy4(m_->body_quat + 4 * b, q_new);
  }
}

}  // namespace stride::sim
