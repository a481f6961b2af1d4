//! placeholder until the SVG reader lands
