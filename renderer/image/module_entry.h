#pragma once
// The module side of module_loader.h: what a module's entry point needs.
#include <new>

#include "image/module_loader.h"
#include "spindle/error.h"

/// A module's entry point: exported from a shared object built with hidden visibility.
#define SPINDLE_MODULE_ENTRY extern "C" __attribute__((visibility("default")))

namespace spindle::modules {

/// The header of this build's table of type `Table`.
template <class Table>
constexpr ModuleHeader headerFor(int abiVersion) {
  return {abiVersion, SPINDLE_VERSION, sizeof(Table)};
}

/// Runs `f`, turning what it throws into a ModuleStatus: nothing may unwind into the
/// executable.
template <class F>
ModuleStatus guarded(F&& f) {
  try {
    f();
    return {};
  } catch (const InputError& e) {
    return {ModuleStatus::Input, e.what()};
  } catch (const IoError& e) {
    return {ModuleStatus::Io, e.what(), e.errorNumber()};
  } catch (const ResourceError& e) {
    return {ModuleStatus::Resource, e.what()};
  } catch (const std::bad_alloc&) {
    return {ModuleStatus::Resource, "out of memory"};
  } catch (const std::exception& e) {
    return {ModuleStatus::Render, e.what()};
  } catch (...) {
    return {ModuleStatus::Render, "unknown error in a Spindle module"};
  }
}

}  // namespace spindle::modules
