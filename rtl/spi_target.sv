// The board's SPI target: how the MCU beside the FPGA reaches the core's registers and the memory
// the core shares (the SPRAM), in SPI mode 0, most significant bit first, over Lanes data lines
// (1: MOSI in, MISO out; 4: quad, the four lines driven by the target after the dummy byte). The
// transactions (docs/spi.md): REG_WRITE, REG_READ, MEM_WRITE, MEM_READ and STATUS, each a command
// byte, its address and its data, ended by CS rising.
//
// SCK, CS and the data lines are sampled with clk_i through two-flop synchronizers: one clock
// domain, SCK up to clk_i / 4. The target changes its output lines just after it sees a rising
// SCK edge, so the master samples them at the next one.
//
// Memory port: the core's (BeatBits-bit words, byte strobes, byte addresses of words, one read in
// flight); the board's arbiter gives this port priority, so a word is taken long before the
// next is complete (at most one word of BeatBits / 8 bytes every 8 / Lanes SCK periods a byte). If it is not, STATUS reports
// OVERRUN (a word dropped) or UNDERRUN (a read byte sent before its word came: sent as 0).
`include "gv_assert.svh"

module spi_target #(
  parameter int unsigned Lanes = 1,       // data lines: 1 or 4
  parameter int unsigned AddrBits = 17,   // the memory is 2^AddrBits bytes (8 to 24: three address bytes)
  parameter int unsigned BeatBits = 64    // the memory port's word: 16 or 64 bits
) (
  input  logic                clk_i,
  input  logic                rst_ni,
  // The SPI pins (synchronized here).
  input  logic                sck_i,
  input  logic                csn_i,
  input  logic [Lanes-1:0]    sdi_i,     // Lanes 1: MOSI; 4: IO3..IO0
  output logic [Lanes-1:0]    sdo_o,     // Lanes 1: MISO; 4: IO3..IO0 while sdo_oe_o
  output logic                sdo_oe_o,  // the target drives the data lines (always 1 for Lanes 1)
  // The core's register port.
  output logic                reg_we_o,
  output logic [7:0]          reg_addr_o,
  output logic [31:0]         reg_wdata_o,
  input  logic [31:0]         reg_rdata_i,
  // The memory port.
  output logic                rd_req_valid_o,
  input  logic                rd_req_ready_i,
  output logic [AddrBits-1:0] rd_req_addr_o,
  input  logic                rd_rsp_valid_i,
  input  logic [BeatBits-1:0] rd_rsp_data_i,
  output logic                wr_valid_o,
  input  logic                wr_ready_i,
  output logic [AddrBits-1:0] wr_addr_o,
  output logic [BeatBits-1:0] wr_data_o,
  output logic [BeatBits/8-1:0] wr_strb_o
);

  localparam int unsigned Bytes = BeatBits / 8;     // bytes per memory word
  localparam int unsigned ByteBits = $clog2(Bytes);  // the byte's address bits within it
  localparam logic [ByteBits-1:0] LastLane = ByteBits'(Bytes - 1);

  localparam int unsigned Edges = 8 / Lanes;  // SCK edges per byte
  localparam int unsigned EdgeBits = Edges > 1 ? $clog2(Edges) : 1;

  typedef enum logic [2:0] {
    CmdRegWrite = 3'd1, CmdRegRead = 3'd2, CmdMemWrite = 3'd3, CmdMemRead = 3'd4, CmdStatus = 3'd5
  } cmd_e;
  typedef enum logic [2:0] {
    SCmd, SAddr, SDummy, SWData, SRData, SIgnore
  } state_e;
  // STATUS flags, sticky until a STATUS transaction sends them.
  localparam int unsigned FBadCmd = 0, FOverrun = 1, FUnderrun = 2, FRange = 3;

  // ------------------------------------------------------------------------------------------
  // Synchronizers: stage 1 is the synchronized value, stage 2 the one a clock before.
  logic [2:0]           sck_q, csn_q;
  logic [Lanes-1:0]     sdi_q [2];
  logic                 rise, cs_end, active;
  logic [Lanes-1:0]     sdi;
  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      sck_q    <= '0;
      csn_q    <= '1;
      sdi_q[0] <= '0;
      sdi_q[1] <= '0;
    end else begin
      sck_q    <= {sck_q[1:0], sck_i};
      csn_q    <= {csn_q[1:0], csn_i};
      sdi_q[0] <= sdi_i;
      sdi_q[1] <= sdi_q[0];
    end
  end
  assign active = !csn_q[1];
  assign rise   = active && sck_q[1] && !sck_q[2];
  assign cs_end = csn_q[1] && !csn_q[2];
  assign sdi    = sdi_q[1];

  // ------------------------------------------------------------------------------------------
  // Bytes in.
  state_e              state_q;
  cmd_e                cmd_q;
  logic [EdgeBits-1:0] edge_q;
  logic [7:0]          in_q;
  logic                byte_done;
  logic [7:0]          byte_in;
  assign byte_done = rise && edge_q == EdgeBits'(Edges - 1);
  assign byte_in = {in_q[7-Lanes:0], sdi};

  logic [1:0]   cnt_q;      // address or data byte within the field
  logic [23:0]  addr_q;     // the memory byte address (or, low byte, the register's)
  logic [23:0]  addr_next;  // the address with this byte shifted in
  logic [23:0]  addr_inc;   // the next byte's address
  logic [31:0]  rword_q;    // REG_READ: the register; MEM_READ: see word_q
  logic [BeatBits-1:0] word_q;  // MEM_WRITE: the word being filled; MEM_READ: the word being sent
  logic [Bytes-1:0]    strb_q;  // MEM_WRITE: its bytes filled
  logic         word_ok_q;  // MEM_READ: word_q holds the word of addr_q
  logic [3:0]   flags_q;
  logic [7:0]   out_q;      // the byte being sent, most significant lanes first
  logic         oe_q;
  logic         far;        // addr_q is beyond the memory
  function automatic logic beyond(input logic [23:0] a);
    beyond = (a >> AddrBits) != 24'd0;
  endfunction
  assign addr_next = {addr_q[15:0], byte_in};
  assign addr_inc  = addr_q + 24'd1;
  assign far       = beyond(addr_q);

  // The memory ports' registers.
  logic                rd_valid_q, rd_wait_q, wr_valid_q;
  logic                rd_stale_q;  // the read in flight belongs to a transaction that ended
  logic                rd_busy;
  assign rd_busy = rd_valid_q || rd_wait_q;
  logic [AddrBits-1:0] rd_addr_q, wr_addr_q;
  logic [BeatBits-1:0] wr_data_q;
  logic [Bytes-1:0]    wr_strb_q;
  assign rd_req_valid_o = rd_valid_q;
  assign rd_req_addr_o  = rd_addr_q;
  assign wr_valid_o     = wr_valid_q;
  assign wr_addr_o      = wr_addr_q;
  assign wr_data_o      = wr_data_q;
  assign wr_strb_o      = wr_strb_q;

  logic        reg_we_q;
  logic [31:0] reg_wdata_q;
  assign reg_we_o    = reg_we_q;
  assign reg_addr_o  = addr_q[7:0];
  assign reg_wdata_o = reg_wdata_q;

  function automatic logic [7:0] lane8(input logic [BeatBits-1:0] w, input logic [ByteBits-1:0] l);
    lane8 = w[8*l +: 8];
  endfunction

  // The next byte to send, at the end of the dummy byte and of each byte sent.
  logic [7:0] send;
  always_comb begin
    logic [1:0] k;  // REG_READ: the register byte after the one sent
    k         = cnt_q + 2'd1;
    send      = 8'd0;
    unique case (cmd_q)
      CmdRegRead: send = state_q == SDummy ? reg_rdata_i[7:0] : (cnt_q == 2'd3 ? 8'd0 : rword_q[8*k +: 8]);
      CmdStatus:  send = state_q == SDummy ? {4'd0, flags_q} : 8'd0;
      CmdMemRead: send = lane8(word_q, state_q == SDummy ? addr_q[ByteBits-1:0] : addr_inc[ByteBits-1:0]);
      default:    send = 8'd0;
    endcase
  end

  always_ff @(posedge clk_i or negedge rst_ni) begin
    if (!rst_ni) begin
      state_q     <= SCmd;
      cmd_q       <= CmdStatus;
      edge_q      <= '0;
      in_q        <= '0;
      cnt_q       <= '0;
      addr_q      <= '0;
      rword_q     <= '0;
      word_q      <= '0;
      strb_q      <= '0;
      word_ok_q   <= 1'b0;
      flags_q     <= '0;
      out_q       <= '0;
      oe_q        <= 1'b0;
      rd_valid_q  <= 1'b0;
      rd_wait_q   <= 1'b0;
      rd_stale_q  <= 1'b0;
      rd_addr_q   <= '0;
      wr_valid_q  <= 1'b0;
      wr_addr_q   <= '0;
      wr_data_q   <= '0;
      wr_strb_q   <= '0;
      reg_we_q    <= 1'b0;
      reg_wdata_q <= '0;
    end else begin
      reg_we_q <= 1'b0;
      if (rd_valid_q && rd_req_ready_i) begin
        rd_valid_q <= 1'b0;
        rd_wait_q  <= 1'b1;
      end
      if (rd_rsp_valid_i) begin
        rd_wait_q  <= 1'b0;
        rd_stale_q <= 1'b0;
        if (!rd_stale_q) begin
          word_q    <= rd_rsp_data_i;
          word_ok_q <= 1'b1;
        end
      end
      if (wr_valid_q && wr_ready_i) wr_valid_q <= 1'b0;

      if (rise) begin
        edge_q <= byte_done ? '0 : edge_q + 1'b1;
        in_q   <= byte_in;
        out_q  <= out_q << Lanes;
      end
      if (byte_done) begin
        unique case (state_q)
          SCmd: begin
            cnt_q <= '0;
            unique case (byte_in)
              8'(CmdRegWrite): begin
                cmd_q   <= CmdRegWrite;
                state_q <= SAddr;
                cnt_q   <= 2'd2;  // one address byte
              end
              8'(CmdRegRead): begin
                cmd_q   <= CmdRegRead;
                state_q <= SAddr;
                cnt_q   <= 2'd2;
              end
              8'(CmdMemWrite): begin  // three address bytes
                cmd_q   <= CmdMemWrite;
                state_q <= SAddr;
              end
              8'(CmdMemRead): begin
                cmd_q   <= CmdMemRead;
                state_q <= SAddr;
              end
              8'(CmdStatus): begin
                cmd_q   <= CmdStatus;
                state_q <= SDummy;
              end
              default: begin
                flags_q[FBadCmd] <= 1'b1;
                state_q <= SIgnore;
              end
            endcase
          end
          SAddr: begin
            addr_q <= addr_next;
            cnt_q  <= cnt_q + 1'b1;
            if (cnt_q == 2'd2) begin
              cnt_q   <= '0;
              state_q <= cmd_q == CmdRegWrite || cmd_q == CmdMemWrite ? SWData : SDummy;
              strb_q  <= '0;
              word_ok_q <= 1'b0;
              if (cmd_q == CmdMemRead) begin
                if (beyond(addr_next)) flags_q[FRange] <= 1'b1;
                else if (rd_busy) flags_q[FUnderrun] <= 1'b1;  // the last transaction's read is still out
                else begin
                  rd_valid_q <= 1'b1;
                  rd_addr_q  <= {addr_next[AddrBits-1:ByteBits], ByteBits'(0)};
                end
              end
            end
          end
          SDummy: begin
            state_q <= SRData;
            oe_q    <= 1'b1;
            out_q   <= send;
            if (cmd_q == CmdRegRead) rword_q <= reg_rdata_i;
            if (cmd_q == CmdStatus) flags_q <= '0;
            if (cmd_q == CmdMemRead) begin
              if (!word_ok_q) begin
                flags_q[FUnderrun] <= !far;
                out_q <= 8'd0;
              end
              // The last byte of a word is being sent: fetch the next word.
              if (addr_q[ByteBits-1:0] == LastLane && !beyond(addr_inc)) begin
                if (rd_busy) flags_q[FUnderrun] <= 1'b1;
                else begin
                  rd_valid_q <= 1'b1;
                  rd_addr_q  <= {addr_inc[AddrBits-1:ByteBits], ByteBits'(0)};
                end
                word_ok_q <= 1'b0;
              end
            end
          end
          SRData: begin
            out_q <= send;
            if (cmd_q == CmdRegRead && cnt_q != 2'd3) cnt_q <= cnt_q + 1'b1;
            if (cmd_q == CmdMemRead) begin
              addr_q <= addr_inc;
              if (beyond(addr_inc)) begin
                flags_q[FRange] <= 1'b1;
                out_q <= 8'd0;
              end else if (addr_inc[ByteBits-1:0] == '0 && !word_ok_q) begin  // the byte opens a word not yet fetched
                flags_q[FUnderrun] <= 1'b1;
                out_q <= 8'd0;
              end
              // The byte sent is its word's last: fetch the next word.
              if (addr_inc[ByteBits-1:0] == LastLane && !beyond(addr_inc + 24'd1)) begin
                if (rd_busy) flags_q[FUnderrun] <= 1'b1;
                else begin
                  rd_valid_q <= 1'b1;
                  rd_addr_q  <= AddrBits'(addr_inc + 24'd1);
                end
                word_ok_q <= 1'b0;
              end
            end
          end
          SWData: begin
            if (cmd_q == CmdRegWrite) begin
              reg_wdata_q <= {byte_in, reg_wdata_q[31:8]};
              cnt_q       <= cnt_q + 1'b1;
              if (cnt_q == 2'd3) begin
                reg_we_q <= 1'b1;
                state_q  <= SIgnore;
              end
            end else begin  // MEM_WRITE: the byte into its lane; a full word goes out
              addr_q <= addr_inc;
              if (far) begin
                flags_q[FRange] <= 1'b1;
              end else begin
                word_q[8*addr_q[ByteBits-1:0] +: 8] <= byte_in;
                strb_q <= addr_q[ByteBits-1:0] == LastLane ? '0 : strb_q | (Bytes'(1) << addr_q[ByteBits-1:0]);
                if (addr_q[ByteBits-1:0] == LastLane) begin
                  if (wr_valid_q && !wr_ready_i) flags_q[FOverrun] <= 1'b1;
                  else begin
                    wr_valid_q <= 1'b1;
                    wr_addr_q  <= {addr_q[AddrBits-1:ByteBits], ByteBits'(0)};
                    wr_data_q  <= word_q;
                    wr_data_q[BeatBits-1 -: 8] <= byte_in;
                    wr_strb_q  <= strb_q | {1'b1, (Bytes-1)'(0)};
                  end
                end
              end
            end
          end
          default: ;  // SIgnore: the rest of the transaction
        endcase
      end

      // CS rising ends the transaction: a partly filled word goes out with its bytes' strobes.
      if (cs_end) begin
        state_q <= SCmd;
        edge_q  <= '0;
        oe_q    <= 1'b0;
        out_q   <= '0;
        strb_q  <= '0;
        if (rd_busy) rd_stale_q <= 1'b1;
        if (state_q == SWData && cmd_q == CmdMemWrite && strb_q != '0) begin
          if (wr_valid_q && !wr_ready_i) flags_q[FOverrun] <= 1'b1;
          else begin
            wr_valid_q <= 1'b1;
            wr_addr_q  <= {addr_q[AddrBits-1:ByteBits], ByteBits'(0)};  // strb_q != 0: addr_q is still in the word
            wr_data_q  <= word_q;
            wr_strb_q  <= strb_q;
          end
        end
      end
      if (!active) edge_q <= '0;
    end
  end

  assign sdo_o    = out_q[7 -: Lanes];
  assign sdo_oe_o = Lanes == 1 ? 1'b1 : oe_q;

  // ------------------------------------------------------------------------------------------
  // Assertions (gv_assert.svh).
  `GV_HANDSHAKE(ReadReq, rd_req_valid_o, rd_req_ready_i, rd_req_addr_o)
  `GV_HANDSHAKE(Write, wr_valid_o, wr_ready_i, {wr_addr_o, wr_data_o, wr_strb_o})
  // One read in flight: no response unless one was asked for, no request while one is out.
  `GV_ASSERT(ResponseExpected, !rd_rsp_valid_i || rd_wait_q)
  `GV_ASSERT(OneRead, !(rd_valid_q && rd_wait_q))
  `GV_ASSERT(LanesSupported, Lanes == 1 || Lanes == 4)

  logic unused_bits;
  assign unused_bits = ^{in_q[7:8-Lanes]};

endmodule
