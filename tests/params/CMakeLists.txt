# Parameters declared once: every declared key of every section, tested from the
# declarations; and the README's key tables against them.
hil_test(test_params SOURCES test_declared_keys.cpp test_code_built.cpp test_gateway_tables.cpp
  LIBS hil::params_catalog yaml-cpp)
target_compile_definitions(test_params PRIVATE HIL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME readme_key_tables COMMAND hil-params --check ${PROJECT_SOURCE_DIR}/README.md)
