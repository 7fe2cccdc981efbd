# Builds the Dockerfile on a hosted runner. Its last step runs the whole test suite (make test,
# serially and on 2 MPI ranks), so the job passes only when the tests do.
name: ci
on: [push, pull_request, workflow_dispatch]
jobs:
  container:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - run: docker build -t fsi .
