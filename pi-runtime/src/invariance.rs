//! Run-time checks of the manifold design (issue 7): placeholder.
