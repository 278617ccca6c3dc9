//! FMI 3.0's numeric types beyond `Float64` and `Int32`, listed once.
//!
//! Everything per type is generated from this one list: the variable's access and XML
//! (`var`), the FMU-state value and its tag (`fmu_state::format`), the typed get and set calls
//! (`instance::component`). Its own module, so that those can each use the list without
//! importing one another.

/// Calls `$callback!` with FMI 3.0's numeric types beyond `Float64` and `Int32`, one row each:
/// the [`crate::VarType`] variant, the Rust type, the constructor and setter of [`crate::Var`],
/// the FMU-state type tag, the FMI 3.0 name and its get and set [`crate::calls::Function`].
macro_rules! with_fmi3_numeric_types {
    ($callback:ident) => {
        $callback! {
            (Float32, f32, float32, set_float32, b'f', "Float32", GetFloat32, SetFloat32),
            (Int8, i8, int8, set_int8, b'b', "Int8", GetInt8, SetInt8),
            (UInt8, u8, uint8, set_uint8, b'c', "UInt8", GetUInt8, SetUInt8),
            (Int16, i16, int16, set_int16, b'h', "Int16", GetInt16, SetInt16),
            (UInt16, u16, uint16, set_uint16, b'H', "UInt16", GetUInt16, SetUInt16),
            (UInt32, u32, uint32, set_uint32, b'u', "UInt32", GetUInt32, SetUInt32),
            (Int64, i64, int64, set_int64, b'l', "Int64", GetInt64, SetInt64),
            (UInt64, u64, uint64, set_uint64, b'q', "UInt64", GetUInt64, SetUInt64),
        }
    };
}
pub(crate) use with_fmi3_numeric_types;
