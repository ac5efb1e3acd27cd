// The overlapping-patch mix shared by kernels `affine` and `blend` (docs/bitstream.md §10.2, §11):
// per entry k, y_k = sat(acc_k >>> frac); then out = (sum_k w_k * y_k + 128) >>> 8. Two pipeline
// stages, advancing together with the kernel's pipe.
module patch_mix #(
  parameter int unsigned SampleWidth = 16,
  parameter int unsigned WeightBits = 9,
  parameter int unsigned AccWidth = 64
) (
  input  logic                          clk_i,
  input  logic                          rst_ni,
  input  logic                          advance_i,
  input  logic                          valid_i,
  input  logic [4*AccWidth-1:0]         acc_i,     // four signed accumulators, entry k at [k*AccWidth +: AccWidth]
  input  logic [4:0]                    frac_i,
  input  logic [4:0]                    bit_depth_i,  // B <= SampleWidth: saturate to B bits
  input  logic [4*WeightBits-1:0]       weight_i,
  output logic                          valid_o,
  output logic signed [SampleWidth-1:0] data_o
);

  localparam int unsigned WeightedWidth = SampleWidth + WeightBits + 1;
  logic signed [AccWidth-1:0] sample_max, sample_min;  // 2^(B-1) - 1 and -2^(B-1)
  assign sample_max = (AccWidth'(1) <<< (bit_depth_i - 5'd1)) - 1;
  assign sample_min = -(AccWidth'(1) <<< (bit_depth_i - 5'd1));

  // Stage 1: shift, saturate, weight.
  logic                            s1_valid_q;
  logic signed [WeightedWidth-1:0] s1_wy_q [4];

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      s1_valid_q <= 1'b0;
    end else if (advance_i) begin
      s1_valid_q <= valid_i;
    end
  end

  always_ff @(posedge clk_i) begin
    if (advance_i && valid_i) begin
      for (int k = 0; k < 4; k++) begin
        logic signed [AccWidth-1:0] y;
        y = $signed(acc_i[k*AccWidth +: AccWidth]) >>> frac_i;
        if (y > sample_max) y = sample_max;
        if (y < sample_min) y = sample_min;
        s1_wy_q[k] <= WeightedWidth'($signed(y[SampleWidth-1:0])) * $signed({1'b0, weight_i[k*WeightBits +: WeightBits]});
      end
    end
  end

  // Stage 2: the weighted sum, rounded.
  logic signed [WeightedWidth+1:0] sum;
  always_comb begin
    sum = (WeightedWidth+2)'(128);
    for (int k = 0; k < 4; k++) sum = sum + (WeightedWidth+2)'(s1_wy_q[k]);
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      valid_o <= 1'b0;
      data_o  <= '0;
    end else if (advance_i) begin
      valid_o <= s1_valid_q;
      if (s1_valid_q) data_o <= SampleWidth'(sum >>> 8);
    end
  end

endmodule
