# groundeye host<->MCU messages. The source of truth for proto/generated/messages.hpp and
# proto/groundeye.dbc: edit here, then run proto/tools/generate.py (a test fails when the
# generated files are stale).
#
#   message <Name> <type id> <CAN base id> <sender: host | mcu | both>
#     <u8|i8|u16|i16|u32|i32> <field_name> [unit]
#     group <EntryType> <field_name> <count> ... end      (a fixed-size array of records)
#   end
#
# Layout rules the generator enforces: little-endian, fields packed in declaration order,
# every field naturally aligned (so no field straddles an 8-byte CAN frame), payload a
# multiple of 4 bytes. CAN frame k of a message carries payload bytes [8k, 8k+8) on
# ID <CAN base id> + k. Lower CAN ID wins arbitration: commands first, hello last.

message MotorCommand 0x10 0x100 host
  u16 seq
  i16 left_mm_s mm/s
  i16 right_mm_s mm/s
  u8  flags          # MotorCommandFlag bits
  u8  reserved
end

message Heartbeat 0x02 0x110 host
  u32 seq
  u32 host_time_ms ms
end

message MotorState 0x11 0x200 mcu
  u32 stamp_us us
  i16 left_velocity_mm_s mm/s
  i16 right_velocity_mm_s mm/s
  i32 left_encoder_counts
  i32 right_encoder_counts
  i16 left_current_ma mA        # kCurrentNotMeasured when the board has no sense resistor
  i16 right_current_ma mA
  u16 left_faults               # MotorFaultBit bits
  u16 right_faults
  u16 applied_seq               # seq of the last motor command acted on
  u8  flags                     # MotorStateFlag bits
  u8  reserved
  i16 left_duty_q15
  i16 right_duty_q15
end

message RangeReport 0x20 0x300 mcu
  u32 stamp_us us
  u8  count
  u8  cycle
  u16 reserved
  group RangerEntry rangers 6
    u16 range_mm mm
    u8  status                  # RangeStatus
    u8  reserved
    u32 stamp_us us
  end
end

message ImuReport 0x21 0x380 mcu
  u32 stamp_us us
  i16 roll_mrad mrad            # complementary filter output
  i16 pitch_mrad mrad
  i16 accel_x_mg mg
  i16 accel_y_mg mg
  i16 accel_z_mg mg
  i16 temperature_cdeg cdegC
  i16 gyro_x_mrad_s mrad/s
  i16 gyro_y_mrad_s mrad/s
  i16 gyro_z_mrad_s mrad/s
  u8  flags                     # ImuFlag bits
  u8  reserved
end

message Status 0x30 0x400 mcu
  u32 uptime_ms ms
  u8  reset_cause               # ResetCause
  u8  failsafe                  # FailsafeState
  u16 faults                    # NodeFault bits
  u32 rx_frames_ok
  u16 crc_errors
  u16 cobs_errors
  u16 oversized_frames
  u16 wrong_version
  u16 sequence_gaps
  u16 rejected_commands
  u16 bad_length
  u16 unknown_type
  u16 tx_dropped
  u16 heartbeat_timeouts
  u16 config_seq                # seq of the configuration in force
  u16 rx_overruns
end

message Config 0x40 0x500 host
  i32 kp_q16                    # duty (Q15) per mm/s of speed error, Q16
  i32 ki_q16                    # duty (Q15) per mm/s*s of integrated error, Q16
  u16 max_speed_mm_s mm/s
  u16 max_accel_mm_s2 mm/s2
  u16 ranger_cycle_ms ms
  u16 ranger_echo_timeout_us us
  u8  ranger_mask
  u8  imu_rate_div              # an IMU report every imu_rate_div-th 100 Hz sample
  u16 heartbeat_timeout_ms ms
  u16 failsafe_decel_mm_s2 mm/s2
  u16 seq
end

message Hello 0x01 0x700 both
  u8  protocol_version          # what the sender speaks
  u8  min_protocol_version      # oldest version the sender accepts
  u8  role                      # Role
  u8  ranger_count
  u32 build_id
end
