# Deployment across hosts, rehearsed on one machine: three network namespaces on a bridge
# (10.77.0.0/24, created and removed by the test), the P1 loop closed with multicast
# discovery, with a discovery server (hil discovery-server) and with unicast peers. Skipped (with the reason) without root.
foreach(mode multicast server unicast)
  add_test(NAME netns_p1_${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/netns_p1.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR} ${mode})
  set_tests_properties(netns_p1_${mode} PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77 LABELS integration)
  if(mode STREQUAL "multicast")  # runs secured: never beside another secured test (docs/fastdds.md#security-handshake-stall)
    set_tests_properties(netns_p1_${mode} PROPERTIES RESOURCE_LOCK dds_security)
  endif()
endforeach()

# systemd unit templates and the container recipe parse.
add_test(NAME deploy_units_parse
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/units_parse.sh ${CMAKE_BINARY_DIR}/bin ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy_units_parse PROPERTIES TIMEOUT 60)
