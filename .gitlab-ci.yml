# Builds the Dockerfile with Docker-in-Docker. Its last step runs the whole test suite (make test,
# serially and on 2 MPI ranks), so the job passes only when the tests do.
container:
  image: docker:27
  services:
    - docker:27-dind
  variables:
    DOCKER_TLS_CERTDIR: "/certs"
  timeout: 1h
  script:
    - docker build -t fsi .
