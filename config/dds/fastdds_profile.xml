<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS participant profile used by every process the project starts (FASTRTPS_DEFAULT_PROFILES_FILE).
  The default shared-memory segment (0.5 MB) is smaller than one 640x480 bgr8 image (921,600 bytes), so
  by default images fall back to fragmented UDP and about a quarter of them are dropped at 60 Hz.
  A 10 MB segment carries them whole through shared memory; UDPv4 stays for discovery and other hosts.

  A running participant announces itself every 0.5 s instead of every 3 s. A process started beside a
  running graph discovered it only at the graph's next announcement: bag_play found the recogniser's
  subscriptions after 0 to 2.3 s (15 starts), and began a demonstration's replay before them when that
  exceeded its wait, so the recogniser missed the bag's first 0.4-0.6 s. With 0.5 s: 0 to 0.65 s (12 starts).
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
      <builtin>
        <discovery_config>
          <leaseAnnouncement>
            <sec>0</sec>
            <nanosec>500000000</nanosec>
          </leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
</profiles>
