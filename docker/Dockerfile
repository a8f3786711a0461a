# jetsim on Debian 12: installs the packages scripts/setup.sh installs, builds, runs the tests and serves the
# simulation on all interfaces. A public address needs a token, taken from the environment at run time:
#   docker build -f docker/Dockerfile -t jetsim .          (from the project root)
#   docker run --rm -p 8080:8080 -e JETSIM_TOKEN=change-me jetsim
# See docker/README.md. Keep JETSIM_PACKAGES equal to JETSIM_PACKAGES in scripts/setup.sh
# (tests/server/test_docker.cpp checks it).
FROM debian:12

ARG JETSIM_PACKAGES="cmake g++ pkg-config \
  clang libclang-rt-14-dev \
  libeigen3-dev libbullet-dev libmujoco-dev libmujoco-samples libqhull-dev liburdfdom-dev nlohmann-json3-dev coinor-libipopt-dev \
  libgtest-dev libgmock-dev libbenchmark-dev \
  libboost-dev \
  libosmesa6-dev libpng-dev libjpeg-dev ffmpeg libavcodec-dev libavformat-dev libavutil-dev libswscale-dev \
  nodejs npm chromium fonts-liberation \
  gnuplot-nox \
  python3 python3-yaml"
ARG JETSIM_RUN_TESTS=1

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $JETSIM_PACKAGES \
 && rm -rf /var/lib/apt/lists/*

WORKDIR /src
COPY . /src
RUN rm -rf build web/node_modules tests/web/node_modules \
 && bash -c 'source scripts/setup.sh && jetsim_install_web web' \
 && if [ "$JETSIM_RUN_TESTS" = 1 ]; then bash -c 'source scripts/setup.sh && jetsim_install_web tests/web'; fi \
 && cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DJETSIM_WERROR=ON \
 && cmake --build build -j "$(nproc)" \
 && if [ "$JETSIM_RUN_TESTS" = 1 ]; then ctest --test-dir build --output-on-failure -j "$(nproc)"; fi

EXPOSE 8080
# no token is baked into the image: `jetsim serve` refuses to start on 0.0.0.0 until JETSIM_TOKEN is set
CMD ["./build/jetsim", "serve", "--bind", "0.0.0.0", "--port", "8080", "--runs-dir", "/src/out/runs"]
