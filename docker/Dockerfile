# Builds the haptic training system on Debian 12 with the project's own setup script.
#   docker build -f docker/Dockerfile -t hvt .
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -q && apt-get install -y -q --no-install-recommends sudo ca-certificates \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /opt/hvt
COPY . /opt/hvt
RUN apt-get update -q && launch-scripts/setup && rm -rf /var/lib/apt/lists/*
RUN HVT_BUILD_DIR=/opt/hvt/build launch-scripts/build -DHVT_BUILD_TESTS=OFF \
    && cmake --install /opt/hvt/build --prefix /usr/local
# Containers of one compose project share a bridge network, not loopback: open discovery to it.
ENTRYPOINT ["haptic_node"]
CMD ["--help"]
