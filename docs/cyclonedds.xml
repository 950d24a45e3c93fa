<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS (0.10, Debian cyclonedds-dev) settings that join a GCMG HIL run on this host
  whose dds.transport is `loopback` (the default) or `udp_loopback`: UDPv4 on 127.0.0.1,
  no multicast, unicast discovery on 127.0.0.1. Not `shm`: shared memory is Fast DDS's own.
  Use: CYCLONEDDS_URI=file://$PWD/docs/cyclonedds.xml ./your_cyclone_program
  Why each setting: docs/interface.md#joining-from-another-vendor.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <!-- The loopback interface only: nothing leaves the host. -->
        <NetworkInterface name="lo"/>
      </Interfaces>
      <!-- Fast DDS's loopback profile discovers by unicast; lo has no multicast route. -->
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <!-- Take a free participant index, so unicast discovery works both ways: Fast DDS
           probes participant indices 0..119 on 127.0.0.1 (maxInitialPeersRange 120,
           docs/fastdds.md#max-initial-peers), and this side probes 0..119 too instead of
           Cyclone's default 0..9. 119 is also the largest index Cyclone accepts. -->
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>119</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
