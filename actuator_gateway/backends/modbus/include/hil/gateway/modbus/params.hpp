// The `modbus` drive backend's parameters (yaml: gateway.modbus) and its registry entry.
// The drives' mapping and scaling are the shared keys (gateway.gimbal*, stepper, wheels);
// what is Modbus's alone is here.
#pragma once

#include "hil/cia402/objects.hpp"
#include "hil/gateway/backend_registry.hpp"
#include "hil/gateway/modbus/registers.hpp"
#include "hil/gateway/params.hpp"

#include <optional>
#include <string>
#include <vector>

namespace hil::gateway::modbus {

/// "modbus": the name in gateway.backend.
inline constexpr const char* kName = "modbus";

/// Drives with a Modbus TCP server of their own (each drive its own IP address), apart
/// from gateway.modbus.host:port (yaml: an entry of gateway.modbus.connections).
struct ModbusConnection {
  /// Address of the drives' Modbus TCP server.
  std::string host = "127.0.0.1";
  /// 502. TCP port.
  int port = 502;
  /// Unit ids of the drives it serves: each a drive of this gateway, in one connection at most.
  Eigen::VectorXd units;
};

/// The Modbus field bus (yaml: gateway.modbus).
struct ModbusParams {
  /// "tcp". tcp | rtu.
  std::string transport = "tcp";
  /// 127.0.0.1. TCP: address of the drives' Modbus server (a lab sets its bench's).
  std::string host = "127.0.0.1";
  /// 1502. TCP port.
  int port = 1502;
  /// none. TCP: drives on servers of their own; every other drive is at host:port.
  std::vector<ModbusConnection> connections;
  /// RTU: serial device, baud, parity (N | E | O), data and stop bits.
  std::string device = "/dev/ttyUSB0";
  int baud = 115200;
  std::string parity = "N";
  int data_bits = 8;
  int stop_bits = 1;
  /// 0.05 s. Response timeout of one request; a timeout is a fault, never silent.
  double timeout_s = 0.05;
  /// 0.5 s. After a bus failure (no connection, a timeout, a lost line) the gateway leaves
  /// the bus alone this long before it tries again, SAFE meanwhile with the failure's
  /// reason: a drive that never answers costs one timeout per interval, not one per step.
  double retry_interval_s = 0.5;
  /// false. Realtime: write each drive's setpoint and read its feedback in one request,
  /// Modbus function 23 (read/write multiple registers), where the drives take it (a drive
  /// that does not answers "illegal function", a fault naming this key). Lockstep writes
  /// every setpoint, then the cycle registers, then reads: it does not use it.
  bool read_write_multiple = false;
  /// true. Realtime: the connections (host:port and gateway.modbus.connections) exchange
  /// at once, one thread each, so a cycle costs the slowest server's requests, not their
  /// sum; false: one after the other. Lockstep goes through them in turn either way.
  bool parallel_connections = true;
  RegisterLayout layout;
  /// Lockstep: unit id and address of the emulator's cycle registers (hil-drive-sim):
  /// [dt_us hi, dt_us lo, cycle hi, cycle lo]; writing them steps every emulated drive.
  int sync_unit_id = 247;
  int sync_address = 0x7000;
  /// none = 10 gateway periods (0.1 s at 10 ms), s; 0 = off. The drives' own
  /// communication watchdog, written at enable (layout.comm_timeout, in ms): a drive that
  /// receives no valid write for this long quick-stops and then reacts as abort_connection
  /// says, so the drives stop when the gateway dies (yaml: drive_watchdog_s).
  std::optional<double> drive_watchdog_s;
  /// fault. The drives' reaction to a silent gateway (0x6007, written with the watchdog):
  /// fault | disable_voltage | quick_stop (yaml: abort_connection).
  cia402::AbortConnection abort_connection = cia402::AbortConnection::kFault;
};

/// The connection (index into connections) serving `unit`, or -1: host:port.
int connection_of(const ModbusParams& m, int unit);
/// The parameters of connection `i` (-1: host:port) as a single bus.
ModbusParams connection_params(const ModbusParams& m, int i);

/// The drive watchdog in effect, s (0 = off): drive_watchdog_s, or 10 gateway periods.
double drive_watchdog(const ModbusParams& m, const GatewayParams& p);

/// Its entry of the backend registry.
BackendInfo backend();

}  // namespace hil::gateway::modbus

namespace hil::gateway {
/// The modbus section of `p` (defaults when never loaded).
inline const modbus::ModbusParams& modbus_params(const GatewayParams& p) {
  return p.backend_params.get<modbus::ModbusParams>(modbus::kName);
}
inline modbus::ModbusParams& modbus_params(GatewayParams& p) {
  return p.backend_params.edit<modbus::ModbusParams>(modbus::kName);
}
}  // namespace hil::gateway
