//! The stable C API (dbtd_*).
