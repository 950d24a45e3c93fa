// hil::security: a keystore is made, then each way an identity becomes unusable is refused,
// naming the file and what was found.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "hil/security/keystore.hpp"

namespace fs = std::filesystem;
using namespace hil::security;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void spit(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

unsigned mode_of(const std::string& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 07777;
}

InitOptions lab_options() {
  InitOptions o;
  o.rules.push_back({"hil/actuator_command", true, true, Protection::kEncrypt, Protection::kEncrypt});
  o.rules.push_back({"hil/plant_state", true, true, Protection::kSign, Protection::kSign});
  o.rules.push_back({"*", true, true, Protection::kNone, Protection::kNone});
  return o;
}

AddOptions controller(const std::string& name = "controller") {
  AddOptions a;
  a.role = "controller";
  a.name = name;
  a.grant.publish = {"hil/actuator_command"};
  a.grant.subscribe = {"hil/plant_state"};
  return a;
}

std::string all(const std::vector<Problem>& problems) {
  std::string s;
  for (const auto& p : problems) s += p.str() + "\n";
  return s;
}

/// True when some problem names `file` with `reason` in its text.
bool has(const std::vector<Problem>& problems, const std::string& file, const std::string& reason) {
  for (const auto& p : problems)
    if (p.file == file && p.reason.find(reason) != std::string::npos) return true;
  return false;
}

/// Replaces the first `from` in the file (the clear-text part of an S/MIME file comes first).
void replace_first(const std::string& path, const std::string& from, const std::string& to) {
  std::string text = slurp(path);
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << path;
  text.replace(at, from.size(), to);
  spit(path, text);
}

class Keystore : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/hil-keystore-XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl), nullptr);
    tmp_ = tmpl;
    dir_ = tmp_ + "/lab";
    paths_.dir = dir_;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(tmp_, ec);
  }
  std::string tmp_, dir_;
  Paths paths_;
};

TEST_F(Keystore, InitCreatesTheFilesWithPrivateKeys) {
  init(dir_, lab_options());
  for (const auto& f : {paths_.identity_ca_cert(), paths_.identity_ca_key(), paths_.permissions_ca_cert(),
                        paths_.permissions_ca_key(), paths_.governance_xml(), paths_.governance_p7s()})
    EXPECT_TRUE(fs::is_regular_file(f)) << f;
  EXPECT_EQ(mode_of(paths_.identity_ca_key()), 0600u);
  EXPECT_EQ(mode_of(paths_.permissions_ca_key()), 0600u);
  EXPECT_EQ(subject_string(paths_.identity_ca_cert()), "CN=hil identity CA,O=hil lab");
  EXPECT_EQ(subject_string(paths_.permissions_ca_cert()), "CN=hil permissions CA,O=hil lab");

  const std::string gov = slurp(paths_.governance_xml());
  EXPECT_NE(gov.find("<min>0</min><max>232</max>"), std::string::npos) << gov;
  EXPECT_NE(gov.find("<discovery_protection_kind>ENCRYPT</discovery_protection_kind>"), std::string::npos);
  EXPECT_NE(gov.find("<rtps_protection_kind>NONE</rtps_protection_kind>"), std::string::npos);
  // In the order given, the "*" rule last.
  const auto command = gov.find("<topic_expression>hil/actuator_command</topic_expression>");
  const auto star = gov.find("<topic_expression>*</topic_expression>");
  ASSERT_NE(command, std::string::npos);
  ASSERT_NE(star, std::string::npos);
  EXPECT_LT(command, star);
  EXPECT_NE(slurp(paths_.governance_p7s()).find("multipart/signed"), std::string::npos);

  add(dir_, controller());
  EXPECT_EQ(mode_of(paths_.key("controller")), 0600u);
}

TEST_F(Keystore, SecondInitIsRefusedNamingTheFile) {
  init(dir_, lab_options());
  try {
    init(dir_, lab_options());
    FAIL() << "second init accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(paths_.identity_ca_cert()), std::string::npos) << e.what();
  }
}

TEST_F(Keystore, InitRefusesAnUnwritableDirectory) {
  spit(tmp_ + "/file", "x");
  try {
    init(tmp_ + "/file/lab", lab_options());
    FAIL() << "init under a file accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp_ + "/file/lab"), std::string::npos) << e.what();
  }
}

TEST_F(Keystore, AddedIdentityChecksClean) {
  init(dir_, lab_options());
  add(dir_, controller());
  add(dir_, controller("operator-anna"));
  EXPECT_TRUE(check_identity(dir_, "controller").empty()) << all(check_identity(dir_, "controller"));
  EXPECT_TRUE(check_identity(dir_, "operator-anna").empty()) << all(check_identity(dir_, "operator-anna"));
  EXPECT_EQ(subject_string(paths_.cert("controller")), "CN=controller,OU=controller,O=hil lab");

  const std::string perm = slurp(paths_.permissions_xml("controller"));
  EXPECT_NE(perm.find("<subject_name>CN=controller,OU=controller,O=hil lab</subject_name>"),
            std::string::npos)
      << perm;
  EXPECT_NE(perm.find("<publish><topics><topic>hil/actuator_command</topic></topics>"
                      "<partitions><partition>*</partition></partitions></publish>"),
            std::string::npos)
      << perm;
  EXPECT_NE(perm.find("<subscribe><topics><topic>hil/plant_state</topic></topics>"
                      "<partitions><partition>*</partition></partitions></subscribe>"),
            std::string::npos)
      << perm;
  EXPECT_NE(perm.find("<default>DENY</default>"), std::string::npos);
  EXPECT_EQ(identities(dir_), (std::vector<std::string>{"controller", "operator-anna"}));
}

TEST_F(Keystore, EmptyGrantSideIsLeftOut) {
  init(dir_, lab_options());
  AddOptions a = controller("viewer");
  a.grant.publish.clear();
  add(dir_, a);
  const std::string perm = slurp(paths_.permissions_xml("viewer"));
  EXPECT_EQ(perm.find("<publish>"), std::string::npos) << perm;
  EXPECT_NE(perm.find("<subscribe>"), std::string::npos) << perm;
  EXPECT_TRUE(check_identity(dir_, "viewer").empty()) << all(check_identity(dir_, "viewer"));
}

TEST_F(Keystore, AddRefusesExistingNameAndMissingCAs) {
  EXPECT_THROW(add(dir_, controller()), Error);  // no keystore yet
  try {
    add(dir_, controller());
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(paths_.identity_ca_cert()), std::string::npos) << e.what();
  }
  init(dir_, lab_options());
  add(dir_, controller());
  try {
    add(dir_, controller());
    FAIL() << "second add accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(paths_.identity_dir("controller")), std::string::npos) << e.what();
  }
}

TEST_F(Keystore, AddRefusesBadNames) {
  init(dir_, lab_options());
  for (const std::string bad : {"a/b", "", "..", "x y"}) {
    EXPECT_THROW(add(dir_, controller(bad)), Error) << "'" << bad << "'";
  }
  EXPECT_TRUE(identities(dir_).empty());
}

TEST_F(Keystore, MissingFileIsNamed) {
  init(dir_, lab_options());
  add(dir_, controller());
  fs::remove(paths_.permissions_p7s("controller"));
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.permissions_p7s("controller"), "missing")) << all(problems);
}

TEST_F(Keystore, KeyReadableByOthersIsRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  fs::permissions(paths_.key("controller"), static_cast<fs::perms>(0644));
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.key("controller"), "mode 0644")) << all(problems);
  EXPECT_TRUE(has(problems, paths_.key("controller"), "chmod 600")) << all(problems);
}

TEST_F(Keystore, ExpiredIdentityIsRefused) {
  init(dir_, lab_options());
  AddOptions a = controller();
  a.not_before_offset_s = -3 * 86400;
  a.days = 1;
  add(dir_, a);
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.cert("controller"), "expired on ")) << all(problems);
  EXPECT_TRUE(has(problems, paths_.permissions_p7s("controller"), "permissions expired on ")) << all(problems);
}

TEST_F(Keystore, NotYetValidIdentityIsRefused) {
  init(dir_, lab_options());
  AddOptions a = controller();
  a.not_before_offset_s = 86400;
  add(dir_, a);
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.cert("controller"), "not valid before ")) << all(problems);
  EXPECT_TRUE(has(problems, paths_.permissions_p7s("controller"), "not valid before ")) << all(problems);
}

TEST_F(Keystore, TamperedPermissionsAreRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  replace_first(paths_.permissions_p7s("controller"), "hil/actuator_command", "hil/actuator_commanx");
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.permissions_p7s("controller"), "does not verify")) << all(problems);
}

TEST_F(Keystore, TamperedGovernanceIsRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  replace_first(paths_.governance_p7s(), "hil/actuator_command", "hil/actuator_commanx");
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.governance_p7s(), "does not verify")) << all(problems);
}

TEST_F(Keystore, CertificateOfAnotherKeystoreIsRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  const std::string other = tmp_ + "/other";
  init(other, lab_options());
  add(other, controller());
  const Paths o{other};
  fs::copy_file(o.cert("controller"), paths_.cert("controller"), fs::copy_options::overwrite_existing);
  fs::copy_file(o.key("controller"), paths_.key("controller"), fs::copy_options::overwrite_existing);
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.cert("controller"), "not signed by this keystore's identity CA"))
      << all(problems);
}

TEST_F(Keystore, PermissionsOfAnotherKeystoreAreRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  const std::string other = tmp_ + "/other";
  init(other, lab_options());
  add(other, controller());
  fs::copy_file(Paths{other}.permissions_p7s("controller"), paths_.permissions_p7s("controller"),
                fs::copy_options::overwrite_existing);
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.permissions_p7s("controller"), "does not verify")) << all(problems);
}

TEST_F(Keystore, KeyOfAnotherIdentityIsRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  add(dir_, controller("operator-anna"));
  fs::copy_file(paths_.key("operator-anna"), paths_.key("controller"), fs::copy_options::overwrite_existing);
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.key("controller"), "does not match")) << all(problems);
}

TEST_F(Keystore, PermissionsOfAnotherIdentityAreRefused) {
  init(dir_, lab_options());
  add(dir_, controller());
  add(dir_, controller("operator-anna"));
  fs::copy_file(paths_.permissions_p7s("operator-anna"), paths_.permissions_p7s("controller"),
                fs::copy_options::overwrite_existing);
  const auto problems = check_identity(dir_, "controller");
  EXPECT_TRUE(has(problems, paths_.permissions_p7s("controller"),
                  "permissions are for 'CN=operator-anna,OU=controller,O=hil lab' but the certificate "
                  "is 'CN=controller,OU=controller,O=hil lab'"))
      << all(problems);
}

TEST_F(Keystore, ProtectionNames) {
  EXPECT_STREQ(protection_name(Protection::kNone), "none");
  EXPECT_STREQ(protection_name(Protection::kSign), "sign");
  EXPECT_STREQ(protection_name(Protection::kEncrypt), "encrypt");
}

}  // namespace
