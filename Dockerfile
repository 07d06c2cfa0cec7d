# grasp-transfer in a container:
#   docker build -t grasp-transfer .
#   docker run --rm -p 7000:7000 -v $PWD/results:/results grasp-transfer demo
FROM python:3.12-slim-bookworm
WORKDIR /opt/grasp-transfer
COPY . .
# The one install step: the same script `make setup` runs (system libraries, venv, package).
RUN VENV=/opt/venv EXTRAS=dev bash scripts/setup.sh && rm -rf /root/.cache
ENV PATH=/opt/venv/bin:$PATH
# Meshcat: inside the container it listens on the container's interfaces so that -p 7000:7000
# reaches it (outside a container it binds 127.0.0.1 only).
ENV GRASP_TRANSFER_MESHCAT_HOST=0.0.0.0
EXPOSE 7000
VOLUME /results
# Relative output folders (results/ by default) land in the mounted volume.
WORKDIR /
ENTRYPOINT ["grasp-transfer"]
CMD ["demo", "--out", "/results"]
