// Formal harness of `idwt` (yosys-smtbmc): lines of any odd length >= 3 (short, so a bounded run
// sees several), any filter, any coefficients and back-pressure, under a configuration held while
// lines stream; the kernel's port assertions must hold. Serial = 1: the low-area form,
// rtl/idwt_serial.sv.
`include "kernel_fv.svh"

module idwt_fv #(
  parameter bit Serial = 1'b0
) (
  input logic               clk_i,
  input logic               rst_ni,
  input logic [1:0]         filter_i,
  input logic [4:0]         bit_depth_i,
  input logic [4:0]         len_i,
  input logic               in_valid_i,
  input logic signed [15:0] in_data_i,
  input logic               out_ready_i
);
  logic               in_ready_o, out_valid_o;
  logic signed [15:0] out_data_o;
  if (Serial) begin : g_serial
    idwt_serial #(.DataWidth(16), .LenBits(5)) dut (.*);
  end else begin : g_fast
    idwt #(.DataWidth(16), .LenBits(5)) dut (.*);
  end

  `FV_RESET
  `FV_COVER_STALL(out_valid_o, out_ready_i)
  `FV_INPUT(in_valid_i, in_ready_o, in_data_i)
  `FV_STABLE({filter_i, bit_depth_i, len_i})
  always @(posedge clk_i) assume (filter_i != 2'd3 && bit_depth_i == 5'd8 && len_i[0] && len_i >= 5'd3 && len_i <= 5'd9);
endmodule
