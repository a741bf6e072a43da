/// @file simulation.hpp
/// @brief RAII ownership of a compiled MuJoCo model and its data, with joint-addressed state access.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>

#include <mujoco/mujoco.h>
#include <Eigen/Core>

#ifndef LANS_MUJOCO_MODEL_DIR
#define LANS_MUJOCO_MODEL_DIR "models"
#endif

namespace lans_mujoco {

/// @brief Directory the task models are read from: `$LANS_MUJOCO_MODEL_DIR` if set, else the build's default.
[[nodiscard]] inline std::filesystem::path model_directory() {
  // The environment variable lets an installed or relocated binary find the XML files.
  if (const char* dir = std::getenv("LANS_MUJOCO_MODEL_DIR"); dir != nullptr && *dir != '\0') return dir;
  return LANS_MUJOCO_MODEL_DIR;
}

/// @brief Full path of one of the shipped task models, e.g. `model_path("hopper.xml")`.
[[nodiscard]] inline std::filesystem::path model_path(std::string_view file) {
  return model_directory() / file;
}

/// @brief Where one joint's coordinates live in qpos and qvel.
struct joint_ref {
  int id = -1;                  ///< joint id in the model
  int qpos_adr = 0;             ///< first qpos coordinate
  int qvel_adr = 0;             ///< first qvel (dof) coordinate
  int nq = 0;                   ///< number of qpos coordinates (free 7, ball 4, slide/hinge 1)
  int nv = 0;                   ///< number of dofs (free 6, ball 3, slide/hinge 1)
  mjtJoint type = mjJNT_HINGE;  ///< joint type
};

/// @brief Number of qpos coordinates of a joint type.
[[nodiscard]] constexpr int joint_nq(mjtJoint t) { return t == mjJNT_FREE ? 7 : t == mjJNT_BALL ? 4 : 1; }
/// @brief Number of dofs of a joint type.
[[nodiscard]] constexpr int joint_nv(mjtJoint t) { return t == mjJNT_FREE ? 6 : t == mjJNT_BALL ? 3 : 1; }

/// @brief A compiled `mjModel` (shared, read-only) and one `mjData` (owned): copyable, movable.
///
/// Copies share the model and duplicate the data, so an evaluation copy of an environment costs
/// one `mj_copyData` and no recompilation.
class simulation {
 public:
  /// @brief Compiles an MJCF file; throws `std::invalid_argument` naming the file if it is missing or
  /// invalid.
  explicit simulation(const std::filesystem::path& xml) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(xml, ec)) {
      throw std::invalid_argument(
          "lans_mujoco::simulation: model file '" + xml.string() +
          "' does not exist (set LANS_MUJOCO_MODEL_DIR to the folder holding the task XMLs)");
    }
    char err[1024] = {0};
    mjModel* m = mj_loadXML(xml.string().c_str(), nullptr, err, sizeof err);
    if (m == nullptr) {
      throw std::invalid_argument("lans_mujoco::simulation: model file '" + xml.string() +
                                  "' failed to compile: " + err);
    }
    model_.reset(m, mj_deleteModel);
    data_.reset(mj_makeData(m));
    if (!data_)
      throw std::runtime_error("lans_mujoco::simulation: mj_makeData failed for '" + xml.string() + "'");
  }

  simulation(const simulation& o)
      : model_(o.model_), data_(mj_copyData(nullptr, o.model_.get(), o.data_.get())) {}
  simulation& operator=(const simulation& o) {
    if (this != &o) *this = simulation(o);
    return *this;
  }
  simulation(simulation&&) noexcept = default;
  simulation& operator=(simulation&&) noexcept = default;
  ~simulation() = default;

  /// @brief The compiled model.
  [[nodiscard]] const mjModel* model() const noexcept { return model_.get(); }
  /// @brief The simulation state.
  [[nodiscard]] mjData* data() noexcept { return data_.get(); }
  /// @brief The simulation state, read-only.
  [[nodiscard]] const mjData* data() const noexcept { return data_.get(); }

  /// @brief Looks a joint up by name; throws `std::invalid_argument` naming it if the model has none.
  [[nodiscard]] joint_ref joint(std::string_view name) const {
    const int id = mj_name2id(model_.get(), mjOBJ_JOINT, std::string(name).c_str());
    if (id < 0)
      throw std::invalid_argument("lans_mujoco::simulation::joint: no joint named '" + std::string(name) +
                                  "'");
    const auto t = static_cast<mjtJoint>(model_->jnt_type[id]);
    return {id, model_->jnt_qposadr[id], model_->jnt_dofadr[id], joint_nq(t), joint_nv(t), t};
  }
  /// @brief Looks a body up by name; throws `std::invalid_argument` naming it if the model has none.
  [[nodiscard]] int body(std::string_view name) const {
    const int id = mj_name2id(model_.get(), mjOBJ_BODY, std::string(name).c_str());
    if (id < 0)
      throw std::invalid_argument("lans_mujoco::simulation::body: no body named '" + std::string(name) + "'");
    return id;
  }

  /// @brief The joint's qpos coordinates (writable view into mjData).
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> qpos(const joint_ref& j) noexcept {
    return {data_->qpos + j.qpos_adr, j.nq};
  }
  /// @brief The joint's qpos coordinates, read-only.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qpos(const joint_ref& j) const noexcept {
    return {data_->qpos + j.qpos_adr, j.nq};
  }
  /// @brief The joint's qvel coordinates (writable view into mjData).
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> qvel(const joint_ref& j) noexcept {
    return {data_->qvel + j.qvel_adr, j.nv};
  }
  /// @brief The joint's qvel coordinates, read-only.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qvel(const joint_ref& j) const noexcept {
    return {data_->qvel + j.qvel_adr, j.nv};
  }
  /// @brief All of qpos (nq).
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> qpos() noexcept { return {data_->qpos, model_->nq}; }
  /// @brief All of qpos, read-only.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qpos() const noexcept { return {data_->qpos, model_->nq}; }
  /// @brief All of qvel (nv).
  [[nodiscard]] Eigen::Map<Eigen::VectorXd> qvel() noexcept { return {data_->qvel, model_->nv}; }
  /// @brief All of qvel, read-only.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qvel() const noexcept { return {data_->qvel, model_->nv}; }
  /// @brief The model's qpos0 (reference configuration), read-only.
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> qpos0() const noexcept {
    return {model_->qpos0, model_->nq};
  }
  /// @brief World position of a body's frame (`xpos`, as left by the last forward evaluation).
  [[nodiscard]] Eigen::Map<const Eigen::Vector3d> xpos(int body) const noexcept {
    return Eigen::Map<const Eigen::Vector3d>(data_->xpos + 3 * body);
  }
  /// @brief External (contact) spatial force on a body, c-frame, [torque(3), force(3)].
  [[nodiscard]] Eigen::Map<const Eigen::Matrix<double, 6, 1>> cfrc_ext(int body) const noexcept {
    return Eigen::Map<const Eigen::Matrix<double, 6, 1>>(data_->cfrc_ext + 6 * body);
  }

 private:
  struct data_deleter {
    void operator()(mjData* d) const noexcept { mj_deleteData(d); }
  };
  std::shared_ptr<mjModel> model_;
  std::unique_ptr<mjData, data_deleter> data_;
};

}  // namespace lans_mujoco
