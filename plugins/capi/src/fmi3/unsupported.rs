//! The FMI 3.0 functions this co-simulation FMU does not offer (model exchange, scheduled
//! execution, clocks, integer, boolean, string and binary variables, serialized states,
//! derivatives): every FMI 3.0 function must be exported, since hosts such as FMPy bind them
//! all when they load the library. Each refuses with `fmi3Error` (instantiation with null);
//! the signatures are those of the standard's `fmi3FunctionTypes.h`, so a host calling one
//! passes what the function expects. Generated from that list; edit the list, not a stub.
#![allow(non_snake_case, unused_variables, clippy::too_many_arguments)]

use std::ffi::{c_char, c_void};

use super::ERROR;

/// Each `name(args);` becomes an exported function of that signature returning fmi3Error.
macro_rules! refused {
    ($($name:ident($($arg:ident: $ty:ty),* $(,)?);)*) => {$(
        /// Not offered by this FMU (see the module documentation).
        #[no_mangle]
        pub extern "C" fn $name($($arg: $ty),*) -> i32 {
            ERROR
        }
    )*};
}

/// Each `name(args);` becomes an exported instantiation function that returns null.
macro_rules! not_instantiable {
    ($($name:ident($($arg:ident: $ty:ty),* $(,)?);)*) => {$(
        /// Not offered: this FMU is co-simulation only.
        #[no_mangle]
        pub extern "C" fn $name($($arg: $ty),*) -> *mut c_void {
            std::ptr::null_mut()
        }
    )*};
}

refused! {
    fmi3ActivateModelPartition(instance: *mut c_void, clockReference: u32, activationTime: f64);
    fmi3CompletedIntegratorStep(
    instance: *mut c_void,
    noSetFMUStatePriorToCurrentPoint: bool,
    enterEventMode: *mut bool,
    terminateSimulation: *mut bool,
);
    fmi3DeserializeFMUState(instance: *mut c_void, serializedState: *mut u8, size: usize, FMUState: *mut *mut c_void);
    fmi3EnterConfigurationMode(instance: *mut c_void);
    fmi3EnterContinuousTimeMode(instance: *mut c_void);
    fmi3EnterEventMode(instance: *mut c_void);
    fmi3EvaluateDiscreteStates(instance: *mut c_void);
    fmi3ExitConfigurationMode(instance: *mut c_void);
    fmi3GetAdjointDerivative(
    instance: *mut c_void,
    unknowns: *const u32,
    nUnknowns: usize,
    knowns: *const u32,
    nKnowns: usize,
    seed: *mut f64,
    nSeed: usize,
    sensitivity: *mut f64,
    nSensitivity: usize,
);
    fmi3GetBinary(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut *mut u8,
    nValues: usize,
);
    fmi3GetBoolean(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut bool,
    nValues: usize,
);
    fmi3GetClock(instance: *mut c_void, valueReferences: *const u32, nValueReferences: usize, values: *mut bool);
    fmi3GetContinuousStateDerivatives(instance: *mut c_void, derivatives: *mut f64, nContinuousStates: usize);
    fmi3GetContinuousStates(instance: *mut c_void, continuousStates: *mut f64, nContinuousStates: usize);
    fmi3GetDirectionalDerivative(
    instance: *mut c_void,
    unknowns: *const u32,
    nUnknowns: usize,
    knowns: *const u32,
    nKnowns: usize,
    seed: *mut f64,
    nSeed: usize,
    sensitivity: *mut f64,
    nSensitivity: usize,
);
    fmi3GetEventIndicators(instance: *mut c_void, eventIndicators: *mut f64, nEventIndicators: usize);
    fmi3GetFloat32(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut f32,
    nValues: usize,
);
    fmi3GetInt16(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i16,
    nValues: usize,
);
    fmi3GetInt32(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i32,
    nValues: usize,
);
    fmi3GetInt64(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i64,
    nValues: usize,
);
    fmi3GetInt8(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i8,
    nValues: usize,
);
    fmi3GetIntervalDecimal(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    intervals: *mut f64,
    qualifiers: *mut i32,
);
    fmi3GetIntervalFraction(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    counters: *mut usize,
    resolutions: *mut usize,
    qualifiers: *mut i32,
);
    fmi3GetNominalsOfContinuousStates(instance: *mut c_void, nominals: *mut f64, nContinuousStates: usize);
    fmi3GetNumberOfContinuousStates(instance: *mut c_void, nContinuousStates: *mut usize);
    fmi3GetNumberOfEventIndicators(instance: *mut c_void, nEventIndicators: *mut usize);
    fmi3GetNumberOfVariableDependencies(instance: *mut c_void, valueReference: u32, nDependencies: *mut usize);
    fmi3GetOutputDerivatives(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    orders: *mut i32,
    values: *mut f64,
    nValues: usize,
);
    fmi3GetShiftDecimal(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    shifts: *mut f64,
);
    fmi3GetShiftFraction(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    counters: *mut usize,
    resolutions: *mut usize,
);
    fmi3GetString(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut *const c_char,
    nValues: usize,
);
    fmi3GetUInt16(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut u16,
    nValues: usize,
);
    fmi3GetUInt32(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *const u32,
    nValues: usize,
);
    fmi3GetUInt64(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut usize,
    nValues: usize,
);
    fmi3GetUInt8(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut u8,
    nValues: usize,
);
    fmi3GetVariableDependencies(
    instance: *mut c_void,
    dependent: u32,
    elementIndicesOfDependent: *mut usize,
    independents: *const u32,
    elementIndicesOfIndependents: *mut usize,
    dependencyKinds: *mut i32,
    nDependencies: usize,
);
    fmi3SerializeFMUState(instance: *mut c_void, FMUState: *mut c_void, serializedState: *mut u8, size: usize);
    fmi3SerializedFMUStateSize(instance: *mut c_void, FMUState: *mut c_void, size: *mut usize);
    fmi3SetBinary(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    valueSizes: *mut usize,
    values: *mut *mut u8,
    nValues: usize,
);
    fmi3SetBoolean(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut bool,
    nValues: usize,
);
    fmi3SetClock(instance: *mut c_void, valueReferences: *const u32, nValueReferences: usize, values: *mut bool);
    fmi3SetContinuousStates(instance: *mut c_void, continuousStates: *mut f64, nContinuousStates: usize);
    fmi3SetFloat32(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut f32,
    nValues: usize,
);
    fmi3SetInt16(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i16,
    nValues: usize,
);
    fmi3SetInt32(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i32,
    nValues: usize,
);
    fmi3SetInt64(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i64,
    nValues: usize,
);
    fmi3SetInt8(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut i8,
    nValues: usize,
);
    fmi3SetIntervalDecimal(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    intervals: *mut f64,
);
    fmi3SetIntervalFraction(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    counters: *mut usize,
    resolutions: *mut usize,
);
    fmi3SetShiftDecimal(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    shifts: *mut f64,
);
    fmi3SetShiftFraction(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    counters: *mut usize,
    resolutions: *mut usize,
);
    fmi3SetString(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut *const c_char,
    nValues: usize,
);
    fmi3SetTime(instance: *mut c_void, time: f64);
    fmi3SetUInt16(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut u16,
    nValues: usize,
);
    fmi3SetUInt32(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *const u32,
    nValues: usize,
);
    fmi3SetUInt64(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut usize,
    nValues: usize,
);
    fmi3SetUInt8(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut u8,
    nValues: usize,
);
    fmi3UpdateDiscreteStates(
    instance: *mut c_void,
    discreteStatesNeedUpdate: *mut bool,
    terminateSimulation: *mut bool,
    nominalsOfContinuousStatesChanged: *mut bool,
    valuesOfContinuousStatesChanged: *mut bool,
    nextEventTimeDefined: *mut bool,
    nextEventTime: *mut f64,
);
}

not_instantiable! {
    fmi3InstantiateModelExchange(
    instanceName: *const c_char,
    instantiationToken: *const c_char,
    resourcePath: *const c_char,
    visible: bool,
    loggingOn: bool,
    instanceEnvironment: *mut c_void,
    logMessage: *const c_void,
);
    fmi3InstantiateScheduledExecution(
    instanceName: *const c_char,
    instantiationToken: *const c_char,
    resourcePath: *const c_char,
    visible: bool,
    loggingOn: bool,
    instanceEnvironment: *mut c_void,
    logMessage: *const c_void,
    clockUpdate: *const c_void,
    lockPreemption: *const c_void,
    unlockPreemption: *const c_void,
);
}
