# An image with gaitmap on its PATH for the Kubernetes recipe (build from the repository root:
# docker build -f deploy/k8s/Dockerfile -t gaitmap:latest .). The CPU backend needs nothing
# else; the GPU backend needs the node's Vulkan driver in the image as well.
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo install --locked --path . --root /opt/gaitmap

FROM debian:bookworm-slim
COPY --from=build /opt/gaitmap/bin/gaitmap /usr/local/bin/gaitmap
