<?xml version="1.0" encoding="UTF-8" ?>
<!--
  Fast DDS participant profile for nodes started together (boom-demo, boom.launch.py).

  Fast DDS 2.14 (Jazzy) announces a new participant 5 times, 100 ms apart, then every 3 s.  A
  participant created before the others are up often learns of them only at its next 3 s
  announcement: a remote started with the planner and the sim was ready after 3.6-3.9 s in 8 of
  10 starts here (9 of 10 over UDPv4 alone).  Announcing 20 times in 2 s: all 20 in 0.72-1.18 s
  (bench/discovery_bench.py, bench/discovery.md).
  Everything else keeps Fast DDS's and rmw_fastrtps's defaults.
  boom_planner.ros.discovery_profile applies this file only when FASTRTPS_DEFAULT_PROFILES_FILE
  (or FASTDDS_DEFAULT_PROFILES_FILE) is unset and the RMW is Fast DDS.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="boom_planner_discovery" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>20</count>
              <period><sec>0</sec><nanosec>100000000</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>
  </profiles>
</dds>
