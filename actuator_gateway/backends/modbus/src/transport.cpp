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
  for (const auto& o : objects(m.layout))
    if (o.reg->address >= 0) held_.emplace_back(o.reg->address, o.reg->address + o.reg->words);
  std::sort(held_.begin(), held_.end());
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

bool ModbusTransport::held(int from, int to) const {
  for (const auto& [first, end] : held_) {
    if (from >= to) break;
    if (first > from) return false;  // an address no object holds
    if (end > from) from = end;
  }
  return from >= to;
}

Result ModbusTransport::plan(const std::vector<cia402::Object>& objs, std::vector<const RegisterObject*>& regs,
                             std::vector<Run>& runs) const {
  regs.clear();
  runs.clear();
  for (const auto& o : objs) {
    const RegisterObject& r = find(m_.layout, o);
    if (r.address < 0) return Result::refused(std::string("has no register (gateway.modbus.layout.") + o.name + ")");
    regs.push_back(&r);
  }
  std::vector<const RegisterObject*> sorted = regs;
  std::sort(sorted.begin(), sorted.end(), [](const RegisterObject* a, const RegisterObject* b) { return a->address < b->address; });
  for (const RegisterObject* r : sorted) {
    const int end = r->address + r->words;
    if (!runs.empty()) {
      Run& last = runs.back();
      const int last_end = last.start + last.count;
      if (r->address >= last_end && end - last.start <= 125 && held(last_end, r->address)) {
        last.count = end - last.start;
        continue;
      }
    }
    runs.push_back({r->address, r->words});
  }
  return Result::ok();
}

Result ModbusTransport::fetch(int node, const std::vector<Run>& runs, std::size_t first, std::vector<std::uint16_t>& words,
                              const std::vector<const RegisterObject*>& regs, std::vector<std::int64_t>& values) {
  const int lo = runs.front().start;
  for (std::size_t i = first; i < runs.size(); ++i) {
    modbus_set_slave(ctx_, node);
    ++requests_;
    const Run& r = runs[i];
    if (modbus_read_registers(ctx_, r.start, r.count, words.data() + (r.start - lo)) != r.count)
      return failed("reading " + std::to_string(r.count) + " registers at " + hex(static_cast<std::uint32_t>(r.start)));
  }
  values.assign(regs.size(), 0);
  for (std::size_t k = 0; k < regs.size(); ++k)
    values[k] = decode(*regs[k], m_.layout.word_order, words.data() + (regs[k]->address - lo));
  return Result::ok();
}

Result ModbusTransport::read(int node, const std::vector<cia402::Object>& objs, std::vector<std::int64_t>& values) {
  values.assign(objs.size(), 0);
  std::vector<const RegisterObject*> regs;
  std::vector<Run> runs;
  if (Result r = plan(objs, regs, runs); !r) return r;
  if (!connected_) return Result::bus("reading: not connected");
  if (runs.empty()) return Result::ok();
  std::vector<std::uint16_t> words(static_cast<std::size_t>(runs.back().start + runs.back().count - runs.front().start));
  return fetch(node, runs, 0, words, regs, values);
}

Result ModbusTransport::exchange(int node, const cia402::Object& out, std::int64_t value,
                                 const std::vector<cia402::Object>& in, std::vector<std::int64_t>& values) {
  if (!m_.read_write_multiple) return Transport::exchange(node, out, value, in, values);
  values.assign(in.size(), 0);
  const RegisterObject& w = find(m_.layout, out);
  if (w.address < 0) return Result::refused(std::string("has no register (gateway.modbus.layout.") + out.name + ")");
  std::string why;
  const auto written = encode(w, m_.layout.word_order, value, &why);
  if (!written) return Result::refused(why);
  std::vector<const RegisterObject*> regs;
  std::vector<Run> runs;
  if (Result r = plan(in, regs, runs); !r) return r;
  if (runs.empty()) return write(node, out, value);
  if (!connected_) return Result::bus("writing " + std::string(out.name) + ": not connected");
  std::vector<std::uint16_t> words(static_cast<std::size_t>(runs.back().start + runs.back().count - runs.front().start));
  modbus_set_slave(ctx_, node);
  ++requests_;
  const Run& r0 = runs.front();
  const int nw = static_cast<int>(written->size());
  if (modbus_write_and_read_registers(ctx_, w.address, nw, written->data(), r0.start, r0.count, words.data()) != r0.count) {
    const bool unknown = errno == EMBXILFUN;
    Result r = failed("writing " + std::string(out.name) + " at " + hex(static_cast<std::uint32_t>(w.address)) +
                      " and reading " + std::to_string(r0.count) + " registers at " +
                      hex(static_cast<std::uint32_t>(r0.start)) + " (function 23)");
    // Short enough for ActuatorState.safe_reason (96 characters with the drive's name): the
    // key must survive the cut.
    if (unknown) r.what = "function 23 refused: set gateway.modbus.read_write_multiple: false";
    return r;
  }
  return fetch(node, runs, 1, words, regs, values);
}

}  // namespace hil::gateway::modbus
