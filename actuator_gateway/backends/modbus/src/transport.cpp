#include "hil/gateway/modbus/transport.hpp"

#include "hil/config/config.hpp"

#include <modbus/modbus.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <cerrno>
#include <cmath>
#include <stdexcept>

namespace hil::gateway::modbus {

using cia402::hex;
using cia402::Result;

ModbusTransport::ModbusTransport(const ModbusParams& m) : m_(m) {
  if (m.transport == "rtu")
    ctx_ = modbus_new_rtu(m.device.c_str(), m.baud, m.parity.empty() ? 'N' : m.parity[0], m.data_bits, m.stop_bits);
  else
    ctx_ = modbus_new_tcp(m.host.c_str(), m.port);
  if (!ctx_) {
    // A configuration problem like any other: the key, what libmodbus takes, what it was given.
    const bool rtu = m.transport == "rtu";
    config::refuse("hil::gateway::modbus",
                   {config::Issue{"", rtu ? "gateway.modbus.device" : "gateway.modbus.host",
                                  rtu ? "a serial device libmodbus opens" : "an address libmodbus accepts",
                                  "'" + (rtu ? m.device : m.host) + "' (" + modbus_strerror(errno) + ")"}});
  }
  const double t = m.timeout_s;
  modbus_set_response_timeout(ctx_, static_cast<std::uint32_t>(t), static_cast<std::uint32_t>((t - std::floor(t)) * 1e6));
}

ModbusTransport::~ModbusTransport() {
  disconnect();
  if (ctx_) modbus_free(ctx_);
}

std::string ModbusTransport::where() const {
  if (m_.transport == "rtu") return "modbus rtu " + m_.device + " " + std::to_string(m_.baud) + " baud";
  return "modbus tcp " + m_.host + ":" + std::to_string(m_.port);
}

bool ModbusTransport::connect(std::string* why) {
  if (connected_) return true;
  if (modbus_connect(ctx_) != 0) {
    if (why) *why = where() + ": cannot connect: " + modbus_strerror(errno);
    return false;
  }
  connected_ = true;
  return true;
}

void ModbusTransport::disconnect() {
  if (connected_) modbus_close(ctx_);
  connected_ = false;
}

Result ModbusTransport::failed(const std::string& what) {
  const int e = errno;
  const bool gone = e == ECONNRESET || e == EPIPE || e == EBADF;
  if (gone || (e == ETIMEDOUT && m_.transport != "rtu")) {
    // TCP: after a timeout a late answer could be taken for the next one: start afresh.
    disconnect();
  } else {
    // RTU: the line stays open (closing it makes the other end reset too, and a real
    // adapter loses bytes). After a timeout or an answer that was not ours (a late one),
    // wait one more response timeout for what is still on its way and drop it, so the
    // next request does not read the answer to this one. An exception was a whole answer.
    const bool misaligned = e == ETIMEDOUT || e == EMBBADSLAVE || e == EMBBADDATA || e == EMBBADCRC;
    if (m_.transport == "rtu" && misaligned) std::this_thread::sleep_for(std::chrono::duration<double>(m_.timeout_s));
    modbus_flush(ctx_);
  }
  return Result::bus(what + ": " + modbus_strerror(e));
}

bool ModbusTransport::has(const cia402::Object& o) const { return find(m_.layout, o).address >= 0; }

Result ModbusTransport::write(int node, const cia402::Object& o, std::int64_t value) {
  const RegisterObject& r = find(m_.layout, o);
  if (r.address < 0) return Result::refused(std::string("has no register (gateway.modbus.layout.") + o.name + ")");
  std::string why;
  const auto words = encode(r, m_.layout.word_order, value, &why);
  if (!words) return Result::refused(why);
  return write_registers(node, r.address, *words, std::string(o.name));
}

Result ModbusTransport::write_registers(int unit, int address, const std::vector<std::uint16_t>& words,
                                        const std::string& what) {
  if (!connected_) return Result::bus("writing " + what + " at " + hex(static_cast<std::uint32_t>(address)) + ": not connected");
  modbus_set_slave(ctx_, unit);
  ++requests_;
  const int n = static_cast<int>(words.size());
  if (modbus_write_registers(ctx_, address, n, words.data()) != n)
    return failed("writing " + what + " at " + hex(static_cast<std::uint32_t>(address)));
  return Result::ok();
}

Result ModbusTransport::read(int node, const std::vector<cia402::Object>& objs, std::vector<std::int64_t>& values) {
  values.assign(objs.size(), 0);
  std::vector<const RegisterObject*> regs;
  for (const auto& o : objs) {
    const RegisterObject& r = find(m_.layout, o);
    if (r.address < 0) return Result::refused(std::string("has no register (gateway.modbus.layout.") + o.name + ")");
    regs.push_back(&r);
  }
  if (!connected_) return Result::bus("reading: not connected");
  int lo = 0x10000, hi = -1;
  for (const auto* r : regs) {
    lo = std::min(lo, r->address);
    hi = std::max(hi, r->address + r->words - 1);
  }
  std::vector<const RegisterObject*> sorted = regs;
  std::sort(sorted.begin(), sorted.end(), [](const RegisterObject* a, const RegisterObject* b) { return a->address < b->address; });
  std::vector<std::uint16_t> words(static_cast<std::size_t>(hi - lo + 1));
  for (std::size_t i = 0; i < sorted.size();) {
    const int start = sorted[i]->address;
    int end = start + sorted[i]->words;
    std::size_t j = i + 1;
    while (j < sorted.size() && sorted[j]->address == end && end - start + sorted[j]->words <= 125) end += sorted[j++]->words;
    modbus_set_slave(ctx_, node);
    ++requests_;
    const int count = end - start;
    if (modbus_read_registers(ctx_, start, count, words.data() + (start - lo)) != count)
      return failed("reading " + std::to_string(count) + " registers at " + hex(static_cast<std::uint32_t>(start)));
    i = j;
  }
  for (std::size_t k = 0; k < regs.size(); ++k)
    values[k] = decode(*regs[k], m_.layout.word_order, words.data() + (regs[k]->address - lo));
  return Result::ok();
}

}  // namespace hil::gateway::modbus
