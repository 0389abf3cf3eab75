<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile used by every process the project starts (FASTRTPS_DEFAULT_PROFILES_FILE).
  The default shared-memory segment (0.5 MB) is smaller than one 640x480 bgr8 image (921,600 bytes), so
  by default images fall back to fragmented UDP and about a quarter of them are dropped at 60 Hz.
  A 10 MB segment carries them whole through shared memory; UDPv4 stays for discovery and other hosts.
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>shm_large_segment</transport_id>
      <type>SHM</type>
      <segment_size>10485760</segment_size>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>udp</transport_id>
      <type>UDPv4</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="lfo_default_participant" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>shm_large_segment</transport_id>
        <transport_id>udp</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
