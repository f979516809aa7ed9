//! Aircraft file (TOML) and airfoils (to be written).
