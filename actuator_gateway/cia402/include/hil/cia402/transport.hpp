// The object-dictionary transport under the CiA 402 drive layer: read and write typed
// objects (index/subindex, objects.hpp) of one node of a field bus. A field bus is a
// transport: Modbus maps objects to holding registers (backends/modbus); CANopen would
// use SDOs/PDOs and EtherCAT CoE, with the drive layer unchanged.
#pragma once

#include "hil/cia402/objects.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace hil::cia402 {

/// Outcome of one transport operation.
struct Result {
  enum class Kind {
    kOk,
    kRefused,  ///< not sent: the value does not fit the object as this bus holds it
    kBus,      ///< sent but failed: timeout, exception, lost connection
  };
  Kind kind = Kind::kOk;
  std::string what;  ///< "writing controlword at 0x6040: Connection timed out"; empty when ok

  static Result ok() { return {}; }
  static Result refused(std::string w) { return {Kind::kRefused, std::move(w)}; }
  static Result bus(std::string w) { return {Kind::kBus, std::move(w)}; }
  explicit operator bool() const { return kind == Kind::kOk; }
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// True when the drives on this bus have `o` (a drive without modes of operation, a
  /// layout without a demand position, ...). Objects they lack are neither read nor written.
  virtual bool has(const Object& o) const = 0;
  /// Writes one object of `node`. Never throws.
  virtual Result write(int node, const Object& o, std::int64_t value) = 0;
  /// Reads `objects` of `node` (all present: has() is true for each) into `values`, in the
  /// same order, in as few requests as the bus allows. Never throws.
  virtual Result read(int node, const std::vector<Object>& objects, std::vector<std::int64_t>& values) = 0;
  /// One cyclic exchange with `node`: writes `out` = `value`, then reads `in` into
  /// `values` (as read()). A bus with a combined request (Modbus function 23, a CANopen
  /// RPDO answered by a TPDO) does both in one; here a write, then the reads. A write
  /// that does not fit is kRefused and nothing is sent. Never throws.
  virtual Result exchange(int node, const Object& out, std::int64_t value, const std::vector<Object>& in,
                          std::vector<std::int64_t>& values) {
    if (Result r = write(node, out, value); !r) return r;
    return read(node, in, values);
  }
};

}  // namespace hil::cia402
