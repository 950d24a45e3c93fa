// Drive backends by name, in the manner of ros2_control's hardware plugins: each backend
// brings its parameter section (loader and checks) and its factory; the gateway core
// knows none of them. The backends of a build are registered in one place,
// actuator_gateway/backends/CMakeLists.txt (HIL_GATEWAY_BACKENDS), from which
// backends.hpp's backends() is generated; hil-gateway, the in-process runner, the
// scenario loader and hil-drive-sim all use that one registry.
#pragma once

#include "hil/gateway/drive_backend.hpp"
#include "hil/gateway/params.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace hil::gateway {

/// One drive backend.
struct BackendInfo {
  /// Its name, the value of gateway.backend ("sim", "modbus"), and of its section gateway.NAME.
  std::string name;
  /// One line on its section, the caption of its README table ("the drives as software
  /// models: injected faults").
  std::string meaning;
  /// Declares the keys of its section (inside gateway.NAME) on its struct in
  /// p.backend_params: loading, checking and the README table follow from it. Declared
  /// for every registered backend, whichever is selected.
  std::function<void(config::Visitor& v, GatewayParams& p)> visit;
  /// Appends the problems of p for this backend beyond its declarations: rules across keys
  /// and what it needs of the shared keys (e.g. register resolutions). Called for the
  /// selected backend only.
  std::function<void(const GatewayParams& p, std::vector<config::Issue>& out)> check;
  /// Builds it from params that passed every check. May throw std::invalid_argument.
  std::function<std::unique_ptr<DriveBackend>(const GatewayParams& p)> make;
};

class BackendRegistry {
 public:
  /// Throws std::logic_error on an empty or repeated name or a missing function (a
  /// programming error of the build's registration, not a configuration problem).
  explicit BackendRegistry(std::vector<BackendInfo> backends);

  /// The backend called `name`, or null.
  const BackendInfo* find(const std::string& name) const;
  /// Every name, in registration order ("sim", "modbus").
  std::vector<std::string> names() const;
  const std::vector<BackendInfo>& all() const { return all_; }
  /// checkGatewayParams(p, *this).
  std::vector<config::Issue> check(const GatewayParams& p) const { return checkGatewayParams(p, *this); }
  /// The backend p.backend names, built from p. Throws config::ConfigError (an
  /// std::invalid_argument) listing every problem of check(p) ("expected ..., got ...
  /// (KEY)"), or the backend's own refusal.
  std::unique_ptr<DriveBackend> make(const GatewayParams& p) const;

 private:
  std::vector<BackendInfo> all_;
};

}  // namespace hil::gateway
