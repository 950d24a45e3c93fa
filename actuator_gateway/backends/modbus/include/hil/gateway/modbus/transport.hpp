// CiA 402 objects over Modbus TCP or RTU (libmodbus): the object-dictionary transport of
// the CiA 402 drive layer. It only maps objects to holding registers (the layout) and
// moves words; the drive logic is cia402::Drive's.
//
// Requests are sequential on one connection. Every timeout or exception is a kBus result
// naming the object, the address and libmodbus's reason; after a timeout or a broken
// connection it disconnects (a late answer must not be taken for the next one), and the
// owner connects again. A value that does not fit its register is kRefused and never sent.
#pragma once

#include "hil/cia402/transport.hpp"
#include "hil/gateway/modbus/params.hpp"

#include <cstdint>
#include <string>
#include <vector>

typedef struct _modbus modbus_t;

namespace hil::gateway::modbus {

class ModbusTransport final : public cia402::Transport {
 public:
  /// Throws std::invalid_argument only when libmodbus refuses the settings themselves.
  explicit ModbusTransport(const ModbusParams& m);
  ~ModbusTransport() override;
  ModbusTransport(const ModbusTransport&) = delete;
  ModbusTransport& operator=(const ModbusTransport&) = delete;

  /// Connects unless connected. False with *why ("modbus tcp 127.0.0.1:1502: cannot
  /// connect: Connection refused").
  bool connect(std::string* why);
  void disconnect();
  bool connected() const { return connected_; }
  /// "modbus tcp 127.0.0.1:1502", "modbus rtu /dev/ttyUSB0 115200 baud".
  std::string where() const;

  bool has(const cia402::Object& o) const override;
  cia402::Result write(int node, const cia402::Object& o, std::int64_t value) override;
  /// One request per run of adjacent registers (at most 125): a drive may refuse to read gaps.
  cia402::Result read(int node, const std::vector<cia402::Object>& objects, std::vector<std::int64_t>& values) override;
  /// Raw holding registers, e.g. the emulator's cycle registers; `what` names them in messages.
  cia402::Result write_registers(int unit, int address, const std::vector<std::uint16_t>& words, const std::string& what);

  /// Modbus requests sent so far (for the poll-rate figures in tests).
  std::uint64_t requests() const { return requests_; }

 private:
  cia402::Result failed(const std::string& what);

  ModbusParams m_;
  modbus_t* ctx_ = nullptr;
  bool connected_ = false;
  std::uint64_t requests_ = 0;
};

}  // namespace hil::gateway::modbus
