//! Element quality (QEAS, angles, scaled Jacobian, aspect ratio) and the mesh report.
