# The image of the Kubernetes jobs: the retarder binary and the bundled example scenarios.
#   docker build -f deploy/kubernetes/Dockerfile -t retarder:latest .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p retarder-cli

FROM debian:bookworm-slim
COPY --from=build /src/target/release/retarder /usr/local/bin/retarder
COPY examples /scenarios
ENTRYPOINT []
