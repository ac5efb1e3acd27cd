// Formal harness of `blend` (yosys-smtbmc): as affine_fv.sv, for the blend kernel.
`include "kernel_fv.svh"

module blend_fv #(
  parameter bit Serial = 1'b0  // the kernel's low-area form
) (
  input logic               clk_i,
  input logic               rst_ni,
  input logic [4:0]         frac_i,
  input logic [4:0]         bit_depth_i,
  input logic               global_i,
  input logic               coef_we_i,
  input logic [1:0]         coef_patch_i,
  input logic [1:0]         coef_chan_i,
  input logic [1:0]         coef_sel_i,
  input logic signed [63:0] coef_data_i,
  input logic               in_valid_i,
  input logic [1:0]         in_chan_i,
  input logic signed [7:0]  in_p0_i,
  input logic signed [7:0]  in_p1_i,
  input logic [7:0]         in_patch_i,
  input logic [35:0]        in_weight_i,
  input logic               out_ready_i
);
  logic              in_ready_o, out_valid_o;
  logic signed [7:0] out_data_o;
  blend #(.SampleWidth(8), .PatchBits(2), .Serial(Serial)) dut (.*);

  `FV_RESET
  `FV_COVER_STALL(out_valid_o, out_ready_i)
  `FV_INPUT(in_valid_i, in_ready_o, {in_chan_i, in_p0_i, in_p1_i, in_patch_i, in_weight_i})
  `FV_STABLE({frac_i, bit_depth_i, global_i})
  always @(posedge clk_i)
    assume (frac_i >= 5'd6 && frac_i <= 5'd16 && bit_depth_i == 5'd8 && in_chan_i != 2'd3);
  // b fits the kernel's accumulator (SampleWidth + 24 bits), as the firmware's tables do.
  always @(posedge clk_i) if (coef_we_i && coef_sel_i == 2'd2) assume (coef_data_i[63:31] == '0 || coef_data_i[63:31] == '1);
endmodule
