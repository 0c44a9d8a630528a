//! Step 1: discretization of the permanent boundary (curves → boundary nodes).
