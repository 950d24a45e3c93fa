// hil-drive-sim: a bench's CiA 402 drives over Modbus TCP on 127.0.0.1, described by
// the gateway section of a scenario file, so the modbus backend is tested for real and
// a lab can rehearse a bench configuration before connecting hardware.
//
//   hil-drive-sim --config FILE [--port N] [--log FILE] [--clock lockstep|realtime]
//
// --log writes every value written to a drive register, decoded, one line each:
//   cycle,unit,object,value,accepted
// so a test can prove what did (and did not) reach the drives.
#include "hil/config/config.hpp"
#include "hil/drive_sim/bench.hpp"
#include "hil/gateway/gateway.hpp"

#include <modbus/modbus.h>
#include <sys/select.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

[[noreturn]] void usage(int code) {
  std::fprintf(code ? stderr : stdout,
               "usage: hil-drive-sim --config FILE [--port N] [--log FILE] [--clock lockstep|realtime]\n");
  std::exit(code);
}

// Answers one request from the bench; false when the client must get no answer.
void serve(modbus_t* ctx, hil::drive_sim::Bench& bench, const std::uint8_t* q, int len) {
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
  } else {
    modbus_reply_exception(ctx, q, MODBUS_EXCEPTION_ILLEGAL_FUNCTION);
    return;
  }
  if (a == Answer::kSilent) return;  // a drive that does not answer: the client times out
  modbus_reply_exception(ctx, q,
                         a == Answer::kIllegalValue ? MODBUS_EXCEPTION_ILLEGAL_DATA_VALUE
                                                    : MODBUS_EXCEPTION_ILLEGAL_DATA_ADDRESS);
}

}  // namespace

int main(int argc, char** argv) {
  std::string config, log_file, clock;
  int port = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string k = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(2);
      return argv[++i];
    };
    if (k == "--config") config = value();
    else if (k == "--port") port = std::atoi(value().c_str());
    else if (k == "--log") log_file = value();
    else if (k == "--clock") clock = value();
    else if (k == "-h" || k == "--help") usage(0);
    else usage(2);
  }
  if (config.empty()) usage(2);
  if (!clock.empty() && clock != "lockstep" && clock != "realtime") usage(2);

  hil::gateway::GatewayParams params;
  double period_s = 0.01;
  try {
    const auto doc = hil::config::Document::load(config);
    params = hil::gateway::loadGatewayParams(doc.root());
    const auto run = doc.root().optional_child("run");
    period_s = run.number("gateway_period_s", 0.0, {0.0, 10.0}, "s");
    if (period_s <= 0.0) period_s = run.number("dt_s", 0.01, {1e-6, 10.0}, "s");
    doc.ignore_sections({"run", "dds", "cluster", "spacecraft", "plant", "controller", "expect"});
    doc.finish();
    const auto problems = hil::gateway::checkGatewayParams(params);
    if (!problems.empty()) throw std::invalid_argument(problems.front().str());
  } catch (const std::exception& e) {
    std::cerr << "hil-drive-sim: " << e.what() << std::endl;
    return 1;
  }
  const bool lockstep = clock.empty() ? params.modbus.lockstep_sync : clock == "lockstep";
  if (port == 0) port = params.modbus.port;

  std::FILE* log = nullptr;
  if (!log_file.empty()) {
    log = std::fopen(log_file.c_str(), "w");
    if (!log) {
      std::fprintf(stderr, "hil-drive-sim: cannot write %s: %s\n", log_file.c_str(), std::strerror(errno));
      return 1;
    }
    setvbuf(log, nullptr, _IOLBF, 0);  // complete lines even if the emulator is killed
    std::fprintf(log, "cycle,unit,object,value,accepted\n");
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  hil::drive_sim::Bench bench(params);
  // Loopback only, whatever the file says: the emulator is never on a real network.
  modbus_t* ctx = modbus_new_tcp("127.0.0.1", port);
  const int server = ctx ? modbus_tcp_listen(ctx, 1) : -1;
  if (server < 0) {
    std::fprintf(stderr, "hil-drive-sim: cannot listen on 127.0.0.1:%d: %s\n", port, modbus_strerror(errno));
    return 1;
  }
  std::fprintf(stderr, "hil-drive-sim: %d drives on 127.0.0.1:%d (%s)\n", params.count + 1, port,
               lockstep ? "lockstep: cycle registers step the drives" : "realtime");

  using clk = std::chrono::steady_clock;
  auto next = clk::now() + std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(period_s));
  int client = -1;
  std::uint8_t q[MODBUS_TCP_MAX_ADU_LENGTH];
  while (!g_stop) {
    fd_set fds;
    FD_ZERO(&fds);
    FD_SET(server, &fds);
    if (client >= 0) FD_SET(client, &fds);
    timeval tv{0, 10000};
    if (!lockstep) {
      const auto left = std::chrono::duration_cast<std::chrono::microseconds>(next - clk::now()).count();
      tv.tv_usec = static_cast<suseconds_t>(std::max<long long>(0, std::min<long long>(left, 10000)));
    }
    const int ready = select(std::max(server, client) + 1, &fds, nullptr, nullptr, &tv);
    if (!lockstep && clk::now() >= next) {
      bench.step(period_s);
      next += std::chrono::duration_cast<clk::duration>(std::chrono::duration<double>(period_s));
    }
    if (ready <= 0) continue;
    if (FD_ISSET(server, &fds)) {
      // One gateway at a time; a new connection (a restarted gateway) replaces the old.
      int s = server;
      const int c = modbus_tcp_accept(ctx, &s);
      if (c >= 0) {
        if (client >= 0 && client != c) close(client);
        client = c;
        modbus_set_socket(ctx, client);
      }
    }
    if (client >= 0 && FD_ISSET(client, &fds)) {
      modbus_set_socket(ctx, client);
      const int len = modbus_receive(ctx, q);
      if (len > 0) serve(ctx, bench, q, len);
      else if (len < 0) {
        close(client);
        client = -1;
      }
    }
    if (log)
      for (const auto& w : bench.take_log())
        std::fprintf(log, "%u,%d,%s,%lld,%d\n", w.cycle, w.unit, w.object.c_str(), static_cast<long long>(w.value),
                     w.accepted ? 1 : 0);
  }
  if (client >= 0) close(client);
  close(server);
  modbus_free(ctx);
  if (log) std::fclose(log);
  return 0;
}
