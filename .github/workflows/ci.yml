name: ci
on:
  push:
  pull_request:
jobs:
  ci:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@stable
        with:
          components: rustfmt, clippy
      - uses: Swatinem/rust-cache@v2
      - run: sudo apt-get update && sudo apt-get install -y fonts-dejavu-core fontconfig
      - run: bash .ci/run
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: casestudy
          path: target/casestudy/
