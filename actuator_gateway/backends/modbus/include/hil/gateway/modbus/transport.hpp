// CiA 402 objects over Modbus TCP or RTU (libmodbus): the object-dictionary transport of
// the CiA 402 drive layer. It only maps objects to holding registers (the layout) and
// moves words; the drive logic is cia402::Drive's.
//
// Requests are sequential on one connection. A read is one request per run of adjacent
// registers; a run reads on across the registers of other objects of the layout (the
// drive has them), never across an address the layout does not hold (a drive may refuse
// those). With read_write_multiple an exchange is one function-23 request: the setpoint
// written, then the first run read, in the drive, in that order. Every timeout or exception is a kBus result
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
  /// One request per run of registers (at most 125 each), as above.
  cia402::Result read(int node, const std::vector<cia402::Object>& objects, std::vector<std::int64_t>& values) override;
  /// read_write_multiple: the write and the first run of the read in one function-23
  /// request, the other runs after it; otherwise a write, then the read.
  cia402::Result exchange(int node, const cia402::Object& out, std::int64_t value, const std::vector<cia402::Object>& in,
                          std::vector<std::int64_t>& values) override;
  /// Raw holding registers, e.g. the emulator's cycle registers; `what` names them in messages.
  cia402::Result write_registers(int unit, int address, const std::vector<std::uint16_t>& words, const std::string& what);

  /// Modbus requests sent so far (for the poll-rate figures in tests).
  std::uint64_t requests() const { return requests_; }

 private:
  cia402::Result failed(const std::string& what);
  struct Run {
    int start, count;
  };
  /// The registers of `objs` and the runs that read them.
  cia402::Result plan(const std::vector<cia402::Object>& objs, std::vector<const RegisterObject*>& regs,
                      std::vector<Run>& runs) const;
  /// True when every register in [from, to) belongs to an object of the layout.
  bool held(int from, int to) const;
  /// Reads runs[first..] into `words` (words[0] is runs[0].start) and decodes `values`.
  cia402::Result fetch(int node, const std::vector<Run>& runs, std::size_t first, std::vector<std::uint16_t>& words,
                       const std::vector<const RegisterObject*>& regs, std::vector<std::int64_t>& values);

  ModbusParams m_;
  modbus_t* ctx_ = nullptr;
  bool connected_ = false;
  std::uint64_t requests_ = 0;
  std::vector<std::pair<int, int>> held_;  // [first, end) of each object of the layout, by address
};

}  // namespace hil::gateway::modbus
