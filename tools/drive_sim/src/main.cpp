// hil-drive-sim: a bench's CiA 402 drives over Modbus TCP on 127.0.0.1 or Modbus RTU on
// a serial line, described by the gateway section of a scenario file, so the modbus
// backend is tested for real and a lab can rehearse a bench configuration before
// connecting hardware.
//
//   hil-drive-sim --config FILE [--port N] [--log FILE] [--clock lockstep|realtime]
//                 [--no-read-write-multiple]
//                 [--rtu DEVICE [--baud N] [--parity N|E|O] [--data-bits N] [--stop-bits N]]
//
// The drives answer functions 3 (read holding registers), 6 and 16 (write single /
// multiple registers) and 23 (read/write multiple registers: the write, then the read);
// --no-read-write-multiple makes them answer 23 with "illegal function", as drives
// without it do.
//
// Over TCP the drives of each gateway.modbus.connections entry answer on that entry's port
// of 127.0.0.1 (drives with servers of their own), the others and the cycle registers on
// gateway.modbus.port (or --port); a server stays silent for a unit it does not have.
// --rtu serves RTU on DEVICE (the emulator's end of the line, never the gateway's
// gateway.modbus.device) instead of TCP; the line settings default to the file's
// gateway.modbus baud, parity, data_bits and stop_bits. Every unit of the bench answers
// on that one line, as drives on one RS-485 bus do.
//
// --log writes every value written to a drive register, decoded, one line each:
//   cycle,unit,object,value,accepted
// so a test can prove what did (and did not) reach the drives. What a drive does on its
// own (its communication watchdog, bench.hpp) goes to stderr, one line each:
//   hil-drive-sim: t=12.340 s: unit 1: no valid write for 0.100 s (comm_timeout 100 ms): quick stop, then fault
#include "hil/cli/program.hpp"
#include "hil/config/config.hpp"
#include "hil/drive_sim/bench.hpp"
#include "hil/gateway/backends.hpp"
#include "hil/gateway/modbus/params.hpp"
#include "hil/run/run_config.hpp"

#include <modbus/modbus.h>
#include <sys/select.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Answers one request from the bench (function 23 only when `fc23`, as drives that lack
// it answer "illegal function").
void serve(modbus_t* ctx, hil::drive_sim::Bench& bench, const std::uint8_t* q, int len, bool fc23) {
  using hil::drive_sim::Answer;
  const int h = modbus_get_header_length(ctx);
  const int unit = q[h - 1];
  const int fn = q[h];
  const int addr = (q[h + 1] << 8) | q[h + 2];
  Answer a = Answer::kIllegalAddress;
  std::uint16_t regs[125];
  std::vector<std::uint16_t> words;
  if (fn == MODBUS_FC_READ_HOLDING_REGISTERS) {
    const int count = (q[h + 3] << 8) | q[h + 4];
    if (count < 1 || count > 125) {
      modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE);
      return;
    }
    a = bench.read(unit, addr, count, words);
    if (a == Answer::kOk) {
      // modbus_reply answers from a mapping: build one holding exactly these registers.
      modbus_mapping_t* m = modbus_mapping_new_start_address(0, 0, 0, 0, static_cast<unsigned>(addr),
                                                             static_cast<unsigned>(count), 0, 0);
      std::copy(words.begin(), words.end(), m->tab_registers);
      modbus_reply(ctx, q, len, m);
      modbus_mapping_free(m);
      return;
    }
  } else if (fn == MODBUS_FC_WRITE_SINGLE_REGISTER || fn == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
    if (fn == MODBUS_FC_WRITE_SINGLE_REGISTER) {
      words = {static_cast<std::uint16_t>((q[h + 3] << 8) | q[h + 4])};
    } else {
      const int count = (q[h + 3] << 8) | q[h + 4];
      for (int i = 0; i < count && i < 123; ++i) regs[i] = static_cast<std::uint16_t>((q[h + 6 + 2 * i] << 8) | q[h + 7 + 2 * i]);
      words.assign(regs, regs + std::min(count, 123));
    }
    a = bench.write(unit, addr, words);
    if (a == Answer::kOk) {
      modbus_mapping_t* m = modbus_mapping_new_start_address(0, 0, 0, 0, static_cast<unsigned>(addr),
                                                             static_cast<unsigned>(words.size()), 0, 0);
      modbus_reply(ctx, q, len, m);
      modbus_mapping_free(m);
      return;
    }
  } else if (fn == MODBUS_FC_WRITE_AND_READ_REGISTERS && fc23) {
    // Read/write multiple registers: the write first, then the read, as the standard has it.
    const int count = (q[h + 3] << 8) | q[h + 4];
    const int waddr = (q[h + 5] << 8) | q[h + 6];
    const int wcount = (q[h + 7] << 8) | q[h + 8];
    if (count < 1 || count > 125 || wcount < 1 || wcount > 121 || q[h + 9] != 2 * wcount || len < h + 10 + 2 * wcount) {
      modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE);
      return;
    }
    for (int i = 0; i < wcount; ++i) regs[i] = static_cast<std::uint16_t>((q[h + 10 + 2 * i] << 8) | q[h + 11 + 2 * i]);
    a = bench.write(unit, waddr, std::vector<std::uint16_t>(regs, regs + wcount));
    if (a == Answer::kOk) a = bench.read(unit, addr, count, words);
    if (a == Answer::kOk) {
      // One mapping holding both ranges; modbus_reply stores the written words in it, then
      // answers the read range, which holds what the drive reads after the write.
      const int lo = std::min(addr, waddr), hi = std::max(addr + count, waddr + wcount);
      modbus_mapping_t* m = modbus_mapping_new_start_address(0, 0, 0, 0, static_cast<unsigned>(lo),
                                                             static_cast<unsigned>(hi - lo), 0, 0);
      std::copy(words.begin(), words.end(), m->tab_registers + (addr - lo));
      modbus_reply(ctx, q, len, m);
      modbus_mapping_free(m);
      return;
    }
  } else {
    modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_ILLEGAL_FUNCTION);
    return;
  }
  if (a == Answer::kSilent) return;  // a drive that does not answer: the client times out
  modbus_reply_exception(ctx, q,
                         a == Answer::kIllegalValue ? MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE
                                                    : MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
}

// Modbus RTU CRC-16 (polynomial 0xA001 reflected, initial 0xFFFF), low byte first on the line.
std::uint16_t crc16(const std::uint8_t* p, int n) {
  std::uint16_t crc = 0xFFFF;
  for (int i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int b = 0; b < 8; ++b) crc = (crc & 1u) ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001u) : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

// Reads up to `want` bytes of a frame; false when the line stays silent for `gap_us`
// (the frame ended or broke off) or on a line error (`*hangup` then).
bool read_more(int fd, std::uint8_t* q, int& have, int want, long gap_us, bool* hangup) {
  while (have < want) {
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(fd, &fds);
    timeval tv{0, static_cast<suseconds_t>(gap_us)};
    const int r = select(fd + 1, &fds, nullptr, nullptr, &tv);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    const ssize_t n = ::read(fd, q + have, static_cast<std::size_t>(want - have));
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    if (n <= 0) {
      *hangup = true;
      return false;
    }
    have += static_cast<int>(n);
  }
  return true;
}

// One RTU request off the line, CRC included (as modbus_receive returns it): its
// length, 0 for a frame to drop (bad CRC, broken off), -1 when the line hung up.
// libmodbus 3.1's RTU server cannot be used here: it answers only the one unit of
// modbus_set_slave, ignores requests to any other and then skips the next frame as that
// unit's reply, while the emulator is every drive of the bus. The frame length follows
// from the function code; an unknown function ends at the inter-frame silence.
int receive_rtu(int fd, std::uint8_t* q, long gap_us) {
  bool hangup = false;
  int have = 0;
  if (!read_more(fd, q, have, 2, gap_us, &hangup)) return hangup ? -1 : 0;
  int want = 0;
  const int fn = q[1];
  if (fn == MODBUS_FC_READ_HOLDING_REGISTERS || fn == MODBUS_FC_WRITE_SINGLE_REGISTER) want = 8;
  else if (fn == MODBUS_FC_WRITE_MULTIPLE_REGISTERS) {
    if (!read_more(fd, q, have, 7, gap_us, &hangup)) return hangup ? -1 : 0;
    want = 7 + q[6] + 2;
  } else if (fn == MODBUS_FC_WRITE_AND_READ_REGISTERS) {
    if (!read_more(fd, q, have, 11, gap_us, &hangup)) return hangup ? -1 : 0;
    want = 11 + q[10] + 2;
  } else {
    // Unknown length: take what comes until the line is silent.
    while (have < MODBUS_RTU_MAX_ADU_LENGTH && read_more(fd, q, have, have + 1, gap_us, &hangup)) {}
    if (hangup) return -1;
    want = have;
  }
  if (want > MODBUS_RTU_MAX_ADU_LENGTH || want < 4) {
    tcflush(fd, TCIFLUSH);
    return 0;
  }
  if (!read_more(fd, q, have, want, gap_us, &hangup)) return hangup ? -1 : 0;
  const std::uint16_t crc = crc16(q, want - 2);
  if (q[want - 2] != (crc & 0xFFu) || q[want - 1] != (crc >> 8)) return 0;  // a real drive stays silent too
  return want;
}

struct Options {
  std::string config, log_file, clock, rtu_device, parity;
  int port = 0, baud = 0, data_bits = 0, stop_bits = 0;  // 0: the file's gateway.modbus value
  int connection = -1;      // --connection: the one server to be (0: host:port); -1: all
  long reply_delay_us = 0;  // --reply-delay-us
  bool no_fc23 = false;
};

std::optional<int> parse(int argc, char** argv, Options& o) {
  hil::cli::Program p("hil-drive-sim",
                      "hil-drive-sim: emulated CiA 402 drives of a bench (the gateway section of a scenario) over "
                      "Modbus TCP on 127.0.0.1 or Modbus RTU on a serial line");
  auto& app = p.app();
  app.add_option("--config", o.config, "scenario file (its gateway section)")->required()->type_name("FILE");
  app.add_option("--port", o.port, "TCP port on 127.0.0.1, 1..65535 (default gateway.modbus.port)")
      ->check(hil::cli::integer_in(1, 65535))
      ->type_name("N");
  app.add_option("--log", o.log_file, "write every value written to a drive register: cycle,unit,object,value,accepted")
      ->type_name("FILE");
  app.add_option("--clock", o.clock, "lockstep: the cycle registers step the drives; realtime: the wall clock does")
      ->check(hil::cli::one_of({"lockstep", "realtime"}))
      ->type_name("lockstep|realtime");
  app.add_flag("--no-read-write-multiple", o.no_fc23,
               "answer function 23 (read/write multiple registers) with illegal function, as drives without it do");
  app.add_option("--reply-delay-us", o.reply_delay_us,
                 "answer each request this long after it came, as a drive with a slower Modbus interface does")
      ->check(hil::cli::integer_in(0, 1000000))
      ->type_name("US");
  auto* one = app.add_option("--connection", o.connection,
                             "realtime: be only this server, 0 host:port, N gateway.modbus.connections[N-1] (a bench "
                             "whose drives are devices of their own: one hil-drive-sim each)")
                  ->check(hil::cli::integer_in(0, 16))
                  ->type_name("N");
  auto* rtu = app.add_option("--rtu", o.rtu_device, "serve Modbus RTU on this serial line instead of TCP")
                  ->type_name("DEVICE");
  app.add_option("--baud", o.baud, "RTU baud rate (default gateway.modbus.baud)")
      ->check(hil::cli::integer_in(1, 4000000))
      ->type_name("N")
      ->needs(rtu);
  app.add_option("--parity", o.parity, "RTU parity (default gateway.modbus.parity)")
      ->check(hil::cli::one_of({"N", "E", "O"}))
      ->type_name("N|E|O")
      ->needs(rtu);
  app.add_option("--data-bits", o.data_bits, "RTU data bits, 5..8 (default gateway.modbus.data_bits)")
      ->check(hil::cli::integer_in(5, 8))
      ->type_name("N")
      ->needs(rtu);
  app.add_option("--stop-bits", o.stop_bits, "RTU stop bits, 1 or 2 (default gateway.modbus.stop_bits)")
      ->check(hil::cli::integer_in(1, 2))
      ->type_name("N")
      ->needs(rtu);
  rtu->excludes(one);
  return p.parse(argc, argv);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  // --help, --version and a bad argument end here.
  if (const auto exit = parse(argc, argv, o)) return *exit;

  hil::gateway::GatewayParams params;
  double period_s = 0.01;
  try {
    const auto doc = hil::config::Document::load(o.config);
    const auto run = hil::loadRunConfig(doc.root());  // the run settings every process reads
    params = hil::gateway::loadGatewayParams(doc.root(), run);
    period_s = run.gateway_period_s;                   // dt_s unless the file says otherwise
    doc.ignore_sections({"dds", "cluster", "spacecraft", "plant", "controller", "expect"});
    doc.finish();
    // The drives are served over Modbus whatever gateway.backend says: the modbus checks apply.
    auto as_modbus = params;
    as_modbus.backend = hil::gateway::modbus::kName;
    auto problems = hil::gateway::checkGatewayParams(as_modbus, hil::gateway::backends());
    for (auto& i : problems) i.file = doc.file();  // the file's values: refused as the file's
    if (!problems.empty()) throw hil::config::ConfigError(problems);
  } catch (const std::exception& e) {
    std::cerr << "hil-drive-sim: " << e.what() << std::endl;
    return hil::cli::kConfigRefused;
  }
  const auto& mb = hil::gateway::modbus_params(params);
  const bool lockstep = o.clock.empty() ? params.lockstep : o.clock == "lockstep";
  if (o.port == 0) o.port = mb.port;
  if (o.connection >= 0 && lockstep) {
    // The cycle registers on host:port step every drive of the bench, this process's only.
    std::fprintf(stderr, "hil-drive-sim: --connection: expected --clock realtime (or run.clock realtime in %s), found lockstep\n",
                 o.config.c_str());
    return hil::cli::kUsage;
  }
  if (o.connection > static_cast<int>(mb.connections.size())) {
    std::fprintf(stderr, "hil-drive-sim: --connection: expected 0..%zu (gateway.modbus.connections of %s), found %d\n",
                 mb.connections.size(), o.config.c_str(), o.connection);
    return hil::cli::kUsage;
  }
  const bool rtu = !o.rtu_device.empty();
  if (o.baud == 0) o.baud = mb.baud;
  if (o.parity.empty()) o.parity = mb.parity.empty() ? "N" : mb.parity;
  if (o.data_bits == 0) o.data_bits = mb.data_bits;
  if (o.stop_bits == 0) o.stop_bits = mb.stop_bits;

  std::FILE* log = nullptr;
  if (!o.log_file.empty()) {
    log = std::fopen(o.log_file.c_str(), "w");
    if (!log) {
      std::fprintf(stderr, "hil-drive-sim: cannot write %s: %s\n", o.log_file.c_str(), std::strerror(errno));
      return hil::cli::kOutputIncomplete;
    }
    setvbuf(log, nullptr, _IOLBF, 0);  // complete lines even if the emulator is killed
    std::fprintf(log, "cycle,unit,object,value,accepted\n");
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  hil::drive_sim::Bench bench(params);
  // TCP: loopback only, whatever the file says: the emulator is never on a real network.
  // One listener for gateway.modbus.port (every unit not in a connection, and the cycle
  // registers) and one per gateway.modbus.connections entry (its units only, on its port
  // of 127.0.0.1), as drives with servers of their own. RTU: the serial line named on the
  // command line, every unit on it.
  struct Listener {
    modbus_t* ctx = nullptr;
    int server = -1, link = -1;
    int connection = -1;  // index into gateway.modbus.connections; -1: gateway.modbus.port
    std::string where;
  };
  std::vector<Listener> listeners;
  auto close_all = [&] {
    for (auto& l : listeners) {
      if (rtu) modbus_close(l.ctx);
      else if (l.link >= 0) close(l.link);
      if (l.server >= 0) close(l.server);
      if (l.ctx) modbus_free(l.ctx);
    }
    if (log) std::fclose(log);
  };
  if (rtu) {
    Listener l;
    l.ctx = modbus_new_rtu(o.rtu_device.c_str(), o.baud, o.parity[0], o.data_bits, o.stop_bits);
    if (!l.ctx || modbus_connect(l.ctx) != 0) {
      std::fprintf(stderr, "hil-drive-sim: cannot open %s: %s\n", o.rtu_device.c_str(), modbus_strerror(errno));
      if (l.ctx) modbus_free(l.ctx);
      if (log) std::fclose(log);
      return hil::cli::kProcessFailed;
    }
    l.link = modbus_get_socket(l.ctx);
    l.where = "modbus rtu " + o.rtu_device + " " + std::to_string(o.baud) + " " + std::to_string(o.data_bits) + o.parity +
              std::to_string(o.stop_bits);
    listeners.push_back(l);
  } else {
    for (int c = -1; c < static_cast<int>(mb.connections.size()); ++c) {
      if (o.connection >= 0 && c != o.connection - 1) continue;
      Listener l;
      l.connection = c;
      const int port = c < 0 ? o.port : mb.connections[static_cast<std::size_t>(c)].port;
      l.ctx = modbus_new_tcp("127.0.0.1", port);
      l.server = l.ctx ? modbus_tcp_listen(l.ctx, 1) : -1;
      l.where = "127.0.0.1:" + std::to_string(port);
      listeners.push_back(l);
      if (l.server < 0) {
        std::fprintf(stderr, "hil-drive-sim: cannot listen on %s: %s\n", l.where.c_str(), modbus_strerror(errno));
        close_all();
        return hil::cli::kProcessFailed;
      }
    }
  }
  std::string where = listeners[0].where;
  for (std::size_t i = 1; i < listeners.size(); ++i) where += ", " + listeners[i].where;
  std::fprintf(stderr, "hil-drive-sim: %d drives on %s (%s)\n", params.count + 1, where.c_str(),
               lockstep ? "lockstep: cycle registers step the drives" : "realtime");
  // RTU frames end at 3.5 characters of silence (at least 1.75 ms, as the standard has
  // it above 19200 o.baud); a frame broken off for longer than that is dropped.
  const long gap_us = std::max(1750L, static_cast<long>(3.5 * (1 + o.data_bits + o.stop_bits + (o.parity != "N")) * 1e6 / o.baud));

  using clk = std::chrono::steady_clock;
  auto next = clk::now() + std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(period_s));
  std::uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
  while (!g_stop) {
    if (rtu && listeners[0].link < 0) {
      // The line hung up (the other end closed): reopen it until it is back.
      if (modbus_connect(listeners[0].ctx) == 0) listeners[0].link = modbus_get_socket(listeners[0].ctx);
      else std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    fd_set fds;
    FD_ZERO(&fds);
    int top = -1;
    for (const auto& l : listeners)
      for (const int fd : {l.server, l.link})
        if (fd >= 0) {
          FD_SET(fd, &fds);
          top = std::max(top, fd);
        }
    timeval tv{0, 10000};
    if (!lockstep) {
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(next - clk::now()).count();
      tv.tv_usec = static_cast<suseconds_t>(std::max<long long>(0, std::min<long long>(left, 10000)));
    }
    const int ready = select(top + 1, &fds, nullptr, nullptr, &tv);
    if (!lockstep && clk::now() >= next) {
      bench.step(period_s);
      next += std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(period_s));
    }
    // Watchdog events at once, also while no gateway talks (that is when they happen).
    for (const auto& e : bench.take_events())
      std::fprintf(stderr, "hil-drive-sim: t=%.3f s: unit %d: %s\n", e.t_s, e.unit, e.what.c_str());
    if (ready <= 0) continue;
    for (auto& l : listeners) {
      if (l.server >= 0 && FD_ISSET(l.server, &fds)) {
        // One gateway at a time; a new connection (a restarted gateway) replaces the old.
        int sock = l.server;
        const int c = modbus_tcp_accept(l.ctx, &sock);
        if (c >= 0) {
          if (l.link >= 0 && l.link != c) close(l.link);
          l.link = c;
          modbus_set_socket(l.ctx, l.link);
        }
        continue;  // the accepted socket is polled from the next select on
      }
      if (l.link < 0 || !FD_ISSET(l.link, &fds)) continue;
      if (!rtu) modbus_set_socket(l.ctx, l.link);
      const int len = rtu ? receive_rtu(l.link, q, gap_us) : modbus_receive(l.ctx, q);
      if (len > 0) {
        const int unit = q[modbus_get_header_length(l.ctx) - 1];
        if (rtu) modbus_set_slave(l.ctx, q[0]);  // the unit asked answers
        // A server answers for its own drives only: another unit stays silent.
        if (rtu || hil::gateway::modbus::connection_of(mb, unit) == l.connection) {
          if (o.reply_delay_us > 0) std::this_thread::sleep_for(std::chrono::microseconds(o.reply_delay_us));
          serve(l.ctx, bench, q, len, !o.no_fc23);
        }
      } else if (len < 0) {
        if (rtu) modbus_close(l.ctx);
        else close(l.link);
        l.link = -1;
      }
    }
    for (const auto& e : bench.take_events())  // lockstep: steps come with requests
      std::fprintf(stderr, "hil-drive-sim: t=%.3f s: unit %d: %s\n", e.t_s, e.unit, e.what.c_str());
    if (log)
      for (const auto& w : bench.take_log())
        std::fprintf(log, "%u,%d,%s,%lld,%d\n", w.cycle, w.unit, w.object.c_str(), static_cast<long long>(w.value),
                     w.accepted ? 1 : 0);
  }
  close_all();
  return hil::cli::kDone;
}
