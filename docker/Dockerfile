# The VLRR stack on Debian 12, built exactly as the README's main job builds it: the same
# docker/install-deps.sh, then cmake + ninja. One image for every participant; the
# compose file (docker/compose.yaml) picks the program per service.
#
#   docker build -f docker/Dockerfile -t vlrr .
#   docker run --rm --network host vlrr vlrr mission run --scene scenes/scene1.yaml --no-plots
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /opt/vlrr
# Dependencies first (a layer that changes only with the install script).
COPY docker/install-deps.sh docker/install-deps.sh
RUN bash docker/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
# The main job's build: the participants and the vlrr CLI, no test (the README's first command).
RUN rm -rf build && cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release \
    && cmake --build build
ENV PATH=/opt/vlrr/build/bin:$PATH \
    VLRR_SOURCE_DIR=/opt/vlrr \
    ROS_DOMAIN_ID=0
CMD ["vlrr", "--help"]
