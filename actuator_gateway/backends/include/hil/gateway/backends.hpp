// Every drive backend of this build, and what needs them all: the gateway's full
// parameter loader and the gateway factory. Used by hil-gateway, the in-process runner,
// the scenario loader and hil-drive-sim. The list itself is HIL_GATEWAY_BACKENDS in
// actuator_gateway/backends/CMakeLists.txt (backends.cpp is generated from it).
#pragma once

#include "hil/gateway/backend_registry.hpp"
#include "hil/gateway/gateway.hpp"
#include "hil/gateway/params.hpp"

#include <memory>

namespace hil::gateway {

/// The registry of every backend of this build ("sim", "modbus", in that order).
const BackendRegistry& backends();

/// The gateway's declarations with every backend of this build: visit(v, p, &backends()).
/// The README's gateway tables and the generated key tests walk it.
void visit(config::Visitor& v, GatewayParams& p);

/// loadGatewayParams(root, run, backends()).
GatewayParams loadGatewayParams(const config::Node& root, const RunConfig& run);

/// backends().make(p): the backend p.backend names. Throws config::ConfigError (an
/// std::invalid_argument) naming every problem ("expected one of sim | modbus, got 'profibus' (gateway.backend)").
std::unique_ptr<DriveBackend> make_backend(const GatewayParams& p);

/// A Gateway on make_backend(p). Throws as make_backend and the Gateway do.
Gateway make_gateway(const GatewayParams& p);

}  // namespace hil::gateway
