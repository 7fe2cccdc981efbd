# Builds the Dockerfile on a hosted runner (its last step runs the image's own tests, Makefile
# IMAGE_TESTS), then runs the whole suite in the image, serially and on 2 MPI ranks.
name: ci
on: [push, pull_request, workflow_dispatch]
jobs:
  container:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - run: docker build -t fsi .
      - run: docker run --rm fsi make test
