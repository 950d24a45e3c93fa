# hil::security: the lab's DDS-Security keystore (identity and permissions CAs, identities,
# signed governance and permissions) and its checks. libcrypto only, no DDS: the files are
# made and checked before any participant exists.
find_package(OpenSSL 3 REQUIRED)
add_library(hil_security
  src/keystore.cpp
  src/documents.cpp
  src/check.cpp
  src/crypto.cpp
)
add_library(hil::security ALIAS hil_security)
target_include_directories(hil_security PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hil_security PRIVATE OpenSSL::Crypto)
hil_warnings(hil_security)
