# The container route: the same Debian 13 packages as scripts/setup (scripts/debian-packages.txt).
FROM debian:trixie
ENV DEBIAN_FRONTEND=noninteractive
COPY scripts/debian-packages.txt /tmp/debian-packages.txt
RUN apt-get update \
    && apt-get install -y --no-install-recommends \
       $(sed -e 's/#.*//' -e '/^[[:space:]]*$/d' /tmp/debian-packages.txt) \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . /src
# scripts/setup finds the packages in place (apt-get has nothing to do; the package lists it
# fetched go again) and makes the venv with the editable install.
RUN bash scripts/setup && rm -rf /var/lib/apt/lists/*
ENV OPENBLAS_NUM_THREADS=1 OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# The image's check: the tests that prove its stack (Makefile: IMAGE_TESTS, a few minutes;
# CI runs the whole suite, serially and on 2 ranks, on the host). What the tests leave in
# /tmp and results/ goes; the FFCx JIT cache (/root/.cache/fenics) stays, so runs start warm.
RUN make test-image && rm -rf /tmp/* /src/results
# Absolute, so that `podman run -w DIR` (or docker run -w) still finds it.
ENTRYPOINT ["/src/scripts/fsi-env"]
CMD ["fsi", "--help"]
