<?xml version="1.0" encoding="UTF-8"?>
<!-- The nodes' loopback discovery for a Cyclone DDS program of your own (docs/interop.md
     "Discovery"): CYCLONEDDS_URI=file://$PWD/cyclonedds_loopback.xml ./your_program -->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface address="127.0.0.1"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>24</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
  </Domain>
</CycloneDDS>
