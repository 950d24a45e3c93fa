// The MCAP writer against an independent reader (npm's @mcap/core): channels, schemas,
// messages in order, metadata and statistics, indexed and streamed, CRCs checked.
#include "hil/mcap/writer.hpp"

#include "../support/mcap_reader.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>

namespace {

namespace fs = std::filesystem;

std::string run(const std::string& cmd) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(::popen(cmd.c_str(), "r"), ::pclose);
  char buf[4096];
  size_t n;
  while (p && (n = std::fread(buf, 1, sizeof buf, p.get())) > 0) out.append(buf, n);
  return out;
}

TEST(Mcap, Crc32IsTheIeeeOne) {
  EXPECT_EQ(hil::mcap::crc32("123456789", 9), 0xCBF43926u);
  const std::uint32_t part = hil::mcap::crc32("12345", 5);
  EXPECT_EQ(hil::mcap::crc32("6789", 4, part), 0xCBF43926u);
}

TEST(Mcap, FilesReadBackWithTheReferenceReader) {
  std::string why;
  const std::string modules = hil::test::mcap_reader_dir(HIL_SOURCE_DIR, &why);
  if (modules.empty()) GTEST_SKIP() << why;
  const fs::path file = fs::temp_directory_path() / ("hil-test-" + std::to_string(::getpid()) + ".mcap");
  const std::string schema = R"({"type":"object","properties":{"step":{"type":"integer"},"x_rad":{"type":"number"}}})";
  constexpr int kMessages = 30000;  // several chunks of 1 MiB
  {
    hil::mcap::Writer w(file.string());
    const auto s = w.add_schema("hil::PlantState", "jsonschema", schema);
    const auto a = w.add_channel(s, "hil/plant_state", "json", {{"writer", "plant"}});
    const auto b = w.add_channel(s, "hil/other", "json");
    w.add_metadata("hil.recording", {{"scenario", "gcmg_roll90"}, {"format_version", "1"}});
    for (int i = 0; i < kMessages; ++i) {
      const std::string msg = R"({"step":)" + std::to_string(i) + R"(,"x_rad":0.5,"pad":")" + std::string(40, 'p') + "\"}";
      w.add_message(i % 3 == 2 ? b : a, static_cast<std::uint32_t>(i), 1000000000ULL + static_cast<std::uint64_t>(i) * 1000,
                    999000000ULL + static_cast<std::uint64_t>(i), msg);
    }
    w.close();
  }
  const std::string out =
      run("node '" + std::string(HIL_SOURCE_DIR) + "/tests/support/mcap_read.mjs' '" + modules + "' '" + file.string() + "' 2>&1");
  fs::remove(file);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(out);
  } catch (const std::exception&) {
    FAIL() << "@mcap/core could not read the file:\n" << out;
  }
  ASSERT_EQ(j["channels"].size(), 2u);
  EXPECT_EQ(j["channels"][0]["topic"], "hil/plant_state");
  EXPECT_EQ(j["channels"][0]["message_encoding"], "json");
  EXPECT_EQ(j["channels"][0]["metadata"]["writer"], "plant");
  EXPECT_EQ(j["channels"][0]["schema"]["encoding"], "jsonschema");
  EXPECT_EQ(j["channels"][0]["schema"]["data"], schema);
  EXPECT_EQ(j["messages"]["hil/plant_state"], kMessages - kMessages / 3);
  EXPECT_EQ(j["messages"]["hil/other"], kMessages / 3);
  // In order, each intact.
  const auto& data = j["data"]["hil/plant_state"];
  ASSERT_EQ(data.size(), static_cast<std::size_t>(kMessages - kMessages / 3));
  int expected = 0;
  for (const auto& d : data) {
    if (expected % 3 == 2) ++expected;
    EXPECT_EQ(nlohmann::json::parse(d.get<std::string>())["step"], expected) << d;
    ++expected;
  }
  EXPECT_EQ(j["log_times"]["hil/plant_state"][0], "1000000000");
  ASSERT_EQ(j["metadata"].size(), 1u);
  EXPECT_EQ(j["metadata"][0]["name"], "hil.recording");
  EXPECT_EQ(j["metadata"][0]["entries"]["scenario"], "gcmg_roll90");
  EXPECT_EQ(j["statistics"]["message_count"], kMessages);
  EXPECT_GT(j["statistics"]["chunk_count"].get<int>(), 1);
  EXPECT_TRUE(j["stream_done"].get<bool>()) << "the streaming reader reached the footer";
  EXPECT_EQ(j["streamed"]["Message"], kMessages);
  EXPECT_EQ(j["streamed"]["Footer"], 1);
}

TEST(Mcap, AnEmptyFileIsValid) {
  std::string why;
  const std::string modules = hil::test::mcap_reader_dir(HIL_SOURCE_DIR, &why);
  if (modules.empty()) GTEST_SKIP() << why;
  const fs::path file = fs::temp_directory_path() / ("hil-test-empty-" + std::to_string(::getpid()) + ".mcap");
  {
    hil::mcap::Writer w(file.string());
  }
  const std::string out =
      run("node '" + std::string(HIL_SOURCE_DIR) + "/tests/support/mcap_read.mjs' '" + modules + "' '" + file.string() + "' 2>&1");
  fs::remove(file);
  const auto j = nlohmann::json::parse(out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << out;
  EXPECT_TRUE(j["channels"].empty());
  EXPECT_TRUE(j["stream_done"].get<bool>());
}

TEST(Mcap, AnUnwritablePathIsNamed) {
  try {
    hil::mcap::Writer w("/nonexistent-dir/x.mcap");
    FAIL();
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.mcap"), std::string::npos);
  }
}

}  // namespace
