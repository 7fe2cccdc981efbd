# Builds the Dockerfile with Docker-in-Docker (its last step runs the image's own tests,
# Makefile IMAGE_TESTS), then runs the whole suite in the image, serially and on 2 MPI ranks.
container:
  image: docker:27
  services:
    - docker:27-dind
  variables:
    DOCKER_TLS_CERTDIR: "/certs"
  timeout: 90m
  script:
    - docker build -t fsi .
    - docker run --rm fsi make test
