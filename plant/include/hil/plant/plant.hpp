// Plant model library: the abstract plant every service and tool drives, its datasheet
// and the factory that picks a model from the configuration.
//
// Models (cluster.type x plant.fidelity):
//   gcmg  + reduced    GcmgPlant: P1 section 2.2 (eq. 32-35), the spine's model, unchanged
//   gcmg  + full_order ClusterPlant with the stepper and gimbal-frame inertias
//   vscmg + any        ClusterPlant, variable wheel speeds (P1 section 2.1, eq. 1-15)
//   sgcmg + any        ClusterPlant, constant wheel speeds, no stepper
// reduced: each CMG is its wheel's relative momentum J_s Omega s only (P1 eq. 30-33,
// the "J_s >> J_t, J_g" assumption of P1 eq. 19). full_order: the CMG inertias I_s, I_t,
// I_g of the wheel and gimbal frame take part (P2 eq. 9-16, 30-35; P1 eq. 1, 8-10).
// Optional constant disturbance torque and sensor models (sensors.hpp) for every model.
// No DDS, no I/O; loadPlantParams() only reads the configuration tree.
#pragma once

#include "hil/config/params.hpp"
#include "hil/core/cluster.hpp"
#include "hil/core/types.hpp"
#include "hil/run/run_config.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>

namespace hil::plant {

/// Integration scheme of the plant.
enum class Integrator {
  kRk4,       ///< classic RK4 over the state, renormalised q (physics default)
  kEulerExp,  ///< P1's scheme: explicit Euler on the dynamics and angles, P1 eq. 86 on q with the updated omega
};
inline constexpr config::Named<Integrator> kIntegratorTable[] = {{Integrator::kRk4, "rk4"},
                                                                  {Integrator::kEulerExp, "euler_exp"}};
/// YAML names of plant.integrator.
inline constexpr config::Names<Integrator> kIntegrators{kIntegratorTable};

/// How much of each CMG's inertia the dynamics carry (plant.fidelity).
enum class Fidelity {
  kReduced,    ///< reduced: wheel momentum J_s Omega s only (P1 eq. 30-35)
  kFullOrder,  ///< full_order: + I_s s s^T + I_t t t^T + I_g g g^T and I_g delta_dot g (P2 eq. 16, 33)
};
inline constexpr config::Named<Fidelity> kFidelityTable[] = {{Fidelity::kReduced, "reduced"},
                                                              {Fidelity::kFullOrder, "full_order"}};
/// YAML names of plant.fidelity.
inline constexpr config::Names<Fidelity> kFidelities{kFidelityTable};

/// What drives the gimbals of the model (plant.gimbal_input).
enum class GimbalInput {
  kRate,    ///< rate: the measured gimbal rates and angles (rate servos; the torque follows from the motion)
  /// torque: the applied gimbal-axis torques g_g of ActuatorState (P2 eq. 31-32); the gimbal
  /// angles and rates are states of the model. full_order only, constant-speed wheels.
  kTorque,
};
inline constexpr config::Named<GimbalInput> kGimbalInputTable[] = {{GimbalInput::kRate, "rate"},
                                                                    {GimbalInput::kTorque, "torque"}};
/// YAML names of plant.gimbal_input.
inline constexpr config::Names<GimbalInput> kGimbalInputs{kGimbalInputTable};

/// VSCMG wheel speed bookkeeping (plant.vscmg_wheel_model).
enum class WheelModel {
  kPhysical,          ///< physical: the wheels keep the speed they reach; momentum is conserved
  /// paper_replication: P1's VSCMG figures. Each step the wheel speeds restart from
  /// Omega_des (cluster.wheel_speed_rad_s) without any reaction on the body, then change
  /// by Omega_dot_k dt: Omega_{k+1} = Omega_des + Omega_dot_k dt (docs/design.md#erratum-vscmg-wheels). NOT
  /// momentum-conserving; for comparison with P1 Figures 5-6 and Table 4 only.
  kPaperReplication,
};
inline constexpr config::Named<WheelModel> kWheelModelTable[] = {{WheelModel::kPhysical, "physical"},
                                                                  {WheelModel::kPaperReplication, "paper_replication"}};
/// YAML names of plant.vscmg_wheel_model.
inline constexpr config::Names<WheelModel> kWheelModels{kWheelModelTable};

/// Optional sensor models (plant.sensors); all zero and disabled by default.
struct SensorParams {
  bool enabled = false;                      ///< publish measured attitude and rate
  double attitude_noise_rad = 0.0;           ///< attitude sensor noise, rad (1 sigma per axis, small rotation)
  double gyro_noise_rad_s = 0.0;             ///< gyro white noise, rad/s (1 sigma per axis, per sample)
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();  ///< constant gyro bias, body frame, rad/s
  std::uint64_t seed = 1;                    ///< random seed: the same seed gives the same readings
};

/// Plant datasheet. Defaults are the P1 GCMG case (Tables 1 and 3).
struct PlantParams {
  core::ClusterParams cluster;                                  ///< cluster type, geometry and inertias
  Eigen::Matrix3d inertia_B = Eigen::Matrix3d::Identity();      ///< spacecraft inertia J in B without the CMGs' own central inertias, kg m^2 (P1: diag 1)
  Eigen::Vector4d q0_BN{1, 0, 0, 0};                            ///< initial attitude, scalar-first (P1 q_ini)
  Eigen::Vector3d omega0_B = Eigen::Vector3d::Zero();           ///< initial body rate, rad/s
  core::InitialActuators initial;                               ///< gimbal angles, rates and stepper angle at t = 0 (section initial)
  Integrator integrator = Integrator::kRk4;                     ///< integration scheme
  int substeps = 1;                                             ///< integration substeps per plant step, -
  double dt_s = 0.01;                                           ///< plant step, s (P1 Table 1)
  double duration_s = 20.0;                                     ///< run length, s; state().final_sample at the last step (<= 0: never)
  Fidelity fidelity = Fidelity::kReduced;                       ///< CMG inertias in the dynamics or not
  WheelModel vscmg_wheel_model = WheelModel::kPhysical;         ///< vscmg: physical or P1 paper replication
  GimbalInput gimbal_input = GimbalInput::kRate;                ///< rate (measured motion) or torque (P2 eq. 31) inputs
  Eigen::Vector3d disturbance_torque_N = Eigen::Vector3d::Zero();  ///< constant external torque, INERTIAL frame N, N m
  SensorParams sensors;                                         ///< optional measured attitude/rate
};

/// The spacecraft, initial and plant keys, declared once (the cluster's are
/// core::visit's, the run's RunConfig's).
void visit(config::Visitor& v, PlantParams& p);

/// Every problem of `p` for any model: the cluster's (core::check), the declared
/// ranges and sizes (N of cluster.count), and the cross-field rules: a rigid body's
/// inertia, a plant step > 0, no stepper angle without a stepper, gimbal_input torque
/// only with full_order, constant-speed wheels and I_g > 0, paper_replication only for
/// a vscmg. Keys are the YAML keys; the loader and the constructors use it alike.
std::vector<config::Issue> check(const PlantParams& p);

/// Reads cluster.* (core::loadClusterParams), spacecraft.*, initial.* and plant.*;
/// dt_s and duration_s come from `run`. Problems are recorded on the document with
/// the key and the numbers (a singular, non-symmetric or non-positive inertia, ...).
PlantParams loadPlantParams(const hil::config::Node& root, const RunConfig& run);

/// A spacecraft with a CMG cluster, driven by the measured actuator state. Holds the
/// state at step k. Only the constructor throws; the loop never does.
class Plant {
 public:
  virtual ~Plant() = default;

  virtual const PlantParams& params() const = 0;
  virtual const core::GcmgCluster& cluster() const = 0;

  /// State at the current step k (t_s = k dt, computed; h_cluster_B is the cluster's
  /// momentum in B; measured fields filled when sensors are enabled).
  virtual const PlantStateData& state() const = 0;

  /// Integrates over dt with these gimbal and stepper rates held and the wheels going
  /// linearly to `wheel_speed` (vscmg; size N, or empty: unchanged). Never throws;
  /// ignores inputs of the wrong size, non-finite inputs or dt <= 0.
  virtual void advance(const Eigen::VectorXd& gimbal_rate, double stepper_rate, double dt,
                       const Eigen::VectorXd& wheel_speed = Eigen::VectorXd()) = 0;

  /// Overwrites the actuator positions with measured ones (wrong size/non-finite: ignored).
  virtual void sync_actuators(const Eigen::VectorXd& gimbal_angle, double stepper_angle) = 0;

  /// Realtime rejoin of a running bench (docs/interface.md#rejoin): the step counter goes
  /// to k (t = k dt), the actuators to where the drives report them (gimbal angles and
  /// rates if N of each, the stepper's angle and rate; vscmg: the wheel speeds if N),
  /// the body keeps its attitude and rate (a new plant: the scenario's initial ones). The
  /// caller has checked `a` (convert::from_idl); a field of the wrong size is ignored.
  virtual void resume_at(std::uint64_t k, const ActuatorStateData& a) = 0;

  /// Lockstep step: a.step must equal state().step, sizes N, all finite (vscmg: also
  /// wheel_speed of size N, > 0). Integrates over dt on the achieved rates and speeds,
  /// takes the measured positions at the END of the interval and k -> k+1. On a bad
  /// `a`: returns false with the reason in *why, state unchanged.
  virtual bool step(const ActuatorStateData& a, std::string* why = nullptr) = 0;

  /// Total angular momentum in the inertial frame, C_NB(q) H_B, N m s (invariant tests).
  virtual Eigen::Vector3d inertial_momentum() const = 0;
};

/// Whether `a` can drive a plant at step `k` with `n` CMGs: the right step, sizes N,
/// every value finite (the stepper's only if `stepper`, the wheels' only if
/// `wheels`). False with the reason in *why otherwise. Shared by every model.
bool usable_actuator_state(const ActuatorStateData& a, std::uint64_t k, int n, bool stepper, bool wheels,
                           std::string* why);
/// The same for torque-driven gimbals: gimbal_torque of size N and finite instead of the
/// gimbal angles and rates (which the drives need not measure).
bool usable_torque_state(const ActuatorStateData& a, std::uint64_t k, int n, bool stepper, std::string* why);

/// The model for `p` (see the table at the top). Throws config::ConfigError (an
/// std::invalid_argument) with check()'s issues if `p` is unusable.
std::unique_ptr<Plant> make_plant(const PlantParams& p);

}  // namespace hil::plant
