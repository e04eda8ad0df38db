# Hardware in the loop (docs/vehicle.md): traverse-vehicle against traverse-sim, both real
# processes talking over the vehicle's links. Host only (traverse-sim is).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME hil_smoke
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_smoke_test.sh $<TARGET_FILE:traverse-sim>
                   $<TARGET_FILE:traverse-vehicle> ${CMAKE_CURRENT_BINARY_DIR}/smoke
                   $<TARGET_FILE:traverse>)
  add_test(NAME hil_device_loss
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_device_loss_test.sh
                   $<TARGET_FILE:traverse-sim> $<TARGET_FILE:traverse-vehicle>
                   ${CMAKE_CURRENT_BINARY_DIR}/device_loss)
  add_test(NAME hil_restart
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_restart_test.sh $<TARGET_FILE:traverse-sim>
                   $<TARGET_FILE:traverse-vehicle> ${CMAKE_CURRENT_BINARY_DIR}/restart)
  # The board split: traverse-sim and three traverse-vehicle processes (about 20 s).
  add_test(NAME hil_smoke_split
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_smoke_split_test.sh
                   $<TARGET_FILE:traverse-sim> $<TARGET_FILE:traverse-vehicle>
                   ${CMAKE_CURRENT_BINARY_DIR}/smoke_split)
  # The fault matrix (docs/faults.md): the cheap rows here, each one smoke run with one fault
  # (about 30 s); the whole matrix with `bash toolchain/faults.sh`.
  foreach(kind can-silence can-busoff gps-silence cameras-lost)
    string(REPLACE "-" "_" name ${kind})
    add_test(NAME hil_fault_${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_fault_test.sh $<TARGET_FILE:traverse-sim>
                     $<TARGET_FILE:traverse-vehicle> ${CMAKE_CURRENT_BINARY_DIR}/fault_${name} ${kind})
    set_tests_properties(hil_fault_${name} PROPERTIES LABELS "integration;hil;faults" TIMEOUT 300
                         RESOURCE_LOCK hil)
  endforeach()
  # Disk full during a save: two smoke runs on a state folder that is a 16 MiB tmpfs (needs root
  # for the mount; skipped without).
  add_test(NAME hil_disk_full
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hil_disk_full_test.sh $<TARGET_FILE:traverse-sim>
                   $<TARGET_FILE:traverse-vehicle> ${CMAKE_CURRENT_BINARY_DIR}/disk_full)
  set_tests_properties(hil_disk_full PROPERTIES LABELS "integration;hil;faults" TIMEOUT 300
                       RESOURCE_LOCK hil SKIP_RETURN_CODE 77)
  set_tests_properties(hil_smoke hil_device_loss hil_restart hil_smoke_split PROPERTIES
                       LABELS "integration;hil" TIMEOUT 300
                       RESOURCE_LOCK hil)
endif()
