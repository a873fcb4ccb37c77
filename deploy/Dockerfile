# objrecon on Debian 12: the first stage builds the Debian package from this source tree
# (scripts/package), the second installs it with apt into a slim Debian 12 image.
#   docker build -f deploy/Dockerfile -t objrecon:0.1.0 .        (from the repository root)
#   docker run --rm -v /data:/data:ro -v /results:/results objrecon:0.1.0 \
#     batch --list /data/sequences.txt --shard 0/4 --out /results --threads 2
FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN OBJRECON_DEPS=build OBJRECON_BUILD=/build \
    OBJRECON_CMAKE_ARGS="-DOBJRECON_BUILD_TESTS=OFF -DOBJRECON_BUILD_BENCHMARKS=OFF" \
    bash scripts/package

FROM debian:12-slim
COPY --from=build /build/objrecon_0.1.0_amd64.deb /tmp/
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends /tmp/objrecon_0.1.0_amd64.deb \
 && rm -rf /var/lib/apt/lists/* /tmp/objrecon_0.1.0_amd64.deb
# An unprivileged user; results go to whatever is mounted (e.g. /results).
RUN useradd --create-home --uid 1000 objrecon
USER objrecon
WORKDIR /home/objrecon
ENTRYPOINT ["objrecon"]
CMD ["--help"]
