// Formal harness of `stitch` (yosys-smtbmc, tests/CMakeLists.txt): any member stream the caller
// may present, any back-pressure; the kernel's port and divider assertions must hold.
`include "kernel_fv.svh"

module stitch_fv (
  input logic              clk_i,
  input logic              rst_ni,
  input logic              in_valid_i,
  input logic signed [7:0] in_data_i,
  input logic              in_last_i,
  input logic [4:0]        in_count_i,
  input logic              out_ready_i
);
  logic              in_ready_o, out_valid_o;
  logic signed [7:0] out_data_o;
  logic [4:0]        out_count_o;
  stitch #(.SampleWidth(8)) dut (.*);

  `FV_RESET
  `FV_COVER_STALL(out_valid_o, out_ready_i)
  `FV_INPUT(in_valid_i, in_ready_o, {in_data_i, in_last_i, in_count_i})
  always @(posedge clk_i) assume (in_count_i >= 5'd2 && in_count_i <= 5'd16);
endmodule
