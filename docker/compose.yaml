# Trainer and student haptic nodes as two services exchanging state directly over DDS.
#   docker compose -f docker/compose.yaml up --build
# Each container has its own network namespace, so discovery uses --lan with unicast peers
# (the service names resolve on the compose network; DDS wants addresses, so fixed IPs).
services:
  trainer:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: hvt:latest
    command: ["--user", "trainer", "--role", "trainer", "--peer", "student", "--dds", "cyclonedds",
              "--lan", "--interface", "172.28.0.10", "--dds-peer", "172.28.0.11", "--duration", "60",
              "--rt"]
    cap_add: [SYS_NICE, IPC_LOCK]
    networks:
      haptic:
        ipv4_address: 172.28.0.10
  student:
    image: hvt:latest
    depends_on: [trainer]
    command: ["--user", "student", "--role", "student", "--peer", "trainer", "--dds", "fastdds",
              "--lan", "--interface", "172.28.0.11", "--dds-peer", "172.28.0.10", "--duration", "60",
              "--rt"]
    cap_add: [SYS_NICE, IPC_LOCK]
    networks:
      haptic:
        ipv4_address: 172.28.0.11
networks:
  haptic:
    ipam:
      config:
        - subnet: 172.28.0.0/24
