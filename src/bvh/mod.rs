//! Traversal of a caller-supplied BVH in obvhs's `Bvh2` node layout (work in progress).
