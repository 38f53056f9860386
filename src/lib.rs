//! pi-control: examples and end-to-end tests live in this package; users depend on `pi-runtime`.
