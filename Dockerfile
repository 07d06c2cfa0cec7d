# grasp-transfer in a container:
#   docker build -t grasp-transfer .
#   docker run --rm -p 7000:7000 -v $PWD/results:/results grasp-transfer demo
# Offline, or to keep prepared objects between --rm runs, mount Drake's model package and the cache:
#   docker run --rm -v $PWD/results:/results -v /path/to/drake_models:/drake_models \
#     -e DRAKE_MODELS_DIR=/drake_models -v grasp-transfer-cache:/cache grasp-transfer demo
# Debian 13's own Python (3.13): `make docker-check` rebuilds this base from Debian's packages
# (debootstrap) and runs the same install and `demo` in it, without a Docker engine.
FROM debian:trixie-slim
WORKDIR /opt/grasp-transfer
COPY . .
# The one install step: Debian's Python, then the script `make setup` runs (system libraries, venv,
# the package with its runtime extras: Ray for batch, no test tools). `make docker-check` runs it too.
RUN bash scripts/image.sh
ENV PATH=/opt/venv/bin:$PATH
# Meshcat: inside the container it listens on the container's interfaces so that -p 7000:7000
# reaches it (outside a container it binds 127.0.0.1 only).
ENV GRASP_TRANSFER_MESHCAT_HOST=0.0.0.0
# Decompositions of YCB objects and user meshes (CoACD, seconds to minutes each): a volume, so that
# a --rm run does not redo them.
ENV GRASP_TRANSFER_CACHE=/cache
EXPOSE 7000
VOLUME /results
VOLUME /cache
# Relative output folders (results/ by default) land in the mounted volume.
WORKDIR /
ENTRYPOINT ["grasp-transfer"]
CMD ["demo", "--out", "/results"]
