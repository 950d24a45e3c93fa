// What the bus-tool tests share: a lockstep run recorded with `hil record` beside it, and
// the rows of a recording.
#pragma once

#include "../integration/bus_probe.hpp"
#include "../integration/harness.hpp"

#include "hil/recording/recording.hpp"

#include <csignal>
#include <string>
#include <vector>

namespace hil::test {

/// Every row of a recorded topic (fails the test when the topic is not recorded or damaged).
inline std::vector<recording::Row> rows_of(const recording::Reader& r, const std::string& topic) {
  std::vector<recording::Row> out;
  const auto* t = r.topic(topic);
  EXPECT_NE(t, nullptr) << topic << " not in " << r.file();
  if (!t) return out;
  const auto end = r.scan(*t, [&](const recording::Row& row) {
    out.push_back(row);
    return true;
  });
  EXPECT_TRUE(end) << end.where;
  return out;
}

/// A lockstep run of `scenario` (plant, controller, gateway) with `hil record --all`
/// among its peers; returns the recording (the test fails when a process does).
inline std::string record_lockstep_run(const TempDir& dir, const TestDomain& domain, const std::string& scenario,
                                       const std::string& db, const std::string& extra_peer = "") {
  const std::string peers = "plant,controller,gateway,recorder" + (extra_peer.empty() ? "" : "," + extra_peer);
  ::setenv("HIL_DOMAIN_ID", domain.str().c_str(), 1);
  auto rec = start(dir, {bin("hil"), "record", "-o", dir / db, "--all", "--peers", peers, "--config", scenario}, db + "-rec");
  auto pl = start(dir, {bin("hil-plant"), "--config", scenario, "--peers", peers}, db + "-pl");
  auto ct = start(dir, {bin("hil-controller"), "--config", scenario, "--peers", peers}, db + "-ct");
  auto gw = start(dir, {bin("hil-gateway"), "--config", scenario, "--peers", peers}, db + "-gw");
  ::unsetenv("HIL_DOMAIN_ID");
  const auto rp = wait(dir, pl, db + "-pl", 90), rc = wait(dir, ct, db + "-ct", 30), rg = wait(dir, gw, db + "-gw", 30);
  const auto rr = wait(dir, rec, db + "-rec", 30);
  EXPECT_EQ(rp.code, 0) << rp.err;
  EXPECT_EQ(rc.code, 0) << rc.err;
  EXPECT_EQ(rg.code, 0) << rg.err;
  EXPECT_EQ(rr.code, 0) << rr.err;
  EXPECT_NE(rr.err.find("hil-recorder: done (plant finished)"), std::string::npos) << rr.err;
  return dir / db;
}

}  // namespace hil::test
