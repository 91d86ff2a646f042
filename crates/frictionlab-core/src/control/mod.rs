//! Motion controllers (see the issue "controllers"): filled in by later work.
