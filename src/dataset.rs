//! TODO(owner): see docs/DESIGN.md
