//! Driver for the ARM CMSDK APB UART (UART0 of the MPS2 boards, at `0x4000_4000`), implementing
//! the `embedded-io` byte-stream traits so the MAVLink link is written against traits only.
//!
//! Registers (ARM DDI 0479): `DATA` +0x0, `STATE` +0x4 (bit 0 TX buffer full, bit 1 RX buffer
//! full), `CTRL` +0x8 (bit 0 TX enable, bit 1 RX enable), `BAUDDIV` +0x10.
//!
//! This is the only module with `unsafe` code besides the stack painter: memory-mapped register
//! access through volatile reads and writes.
#![allow(unsafe_code)]

use core::convert::Infallible;
use core::ptr;

/// Base address of UART0 on the MPS2 AN386 board.
pub const UART0_BASE: usize = 0x4000_4000;

const DATA: usize = 0x0;
const STATE: usize = 0x4;
const CTRL: usize = 0x8;
const BAUDDIV: usize = 0x10;

const STATE_TX_FULL: u32 = 1 << 0;
const STATE_RX_FULL: u32 = 1 << 1;
const CTRL_TX_EN: u32 = 1 << 0;
const CTRL_RX_EN: u32 = 1 << 1;

/// One CMSDK APB UART, owned: create it once with [`CmsdkUart::new`].
#[derive(Debug)]
pub struct CmsdkUart {
    base: usize,
}

impl CmsdkUart {
    /// Takes UART0, sets the baud divider (`clock / baud`, at least 16) and enables TX and RX.
    ///
    /// # Safety
    ///
    /// `base` must be the address of a CMSDK APB UART, and no other `CmsdkUart` may exist for it
    /// (the driver assumes exclusive access to the registers).
    pub unsafe fn new(base: usize, bauddiv: u32) -> Self {
        let uart = Self { base };
        uart.write_reg(BAUDDIV, bauddiv.max(16));
        uart.write_reg(CTRL, CTRL_TX_EN | CTRL_RX_EN);
        uart
    }

    fn read_reg(&self, offset: usize) -> u32 {
        // SAFETY: `base + offset` is one of the UART's 32-bit registers (constructor contract);
        // volatile, because the hardware changes them.
        unsafe { ptr::read_volatile((self.base + offset) as *const u32) }
    }

    fn write_reg(&self, offset: usize, value: u32) {
        // SAFETY: as in `read_reg`; this driver is the registers' only user.
        unsafe { ptr::write_volatile((self.base + offset) as *mut u32, value) }
    }

    /// A received byte, if one is waiting.
    pub fn try_read_byte(&mut self) -> Option<u8> {
        if self.read_reg(STATE) & STATE_RX_FULL != 0 {
            Some((self.read_reg(DATA) & 0xFF) as u8)
        } else {
            None
        }
    }

    /// Sends one byte, waiting while the transmit buffer is full.
    pub fn write_byte(&mut self, byte: u8) {
        while self.read_reg(STATE) & STATE_TX_FULL != 0 {
            core::hint::spin_loop();
        }
        self.write_reg(DATA, u32::from(byte));
    }
}

impl embedded_io::ErrorType for CmsdkUart {
    type Error = Infallible;
}

impl embedded_io::Read for CmsdkUart {
    /// Blocks until at least one byte is available, then returns what is waiting (at most `buf`).
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        let mut n = 0;
        for slot in buf.iter_mut() {
            let byte = if n == 0 {
                loop {
                    if let Some(b) = self.try_read_byte() {
                        break b;
                    }
                    core::hint::spin_loop();
                }
            } else {
                match self.try_read_byte() {
                    Some(b) => b,
                    None => break,
                }
            };
            *slot = byte;
            n += 1;
        }
        Ok(n)
    }
}

impl embedded_io::ReadReady for CmsdkUart {
    fn read_ready(&mut self) -> Result<bool, Infallible> {
        Ok(self.read_reg(STATE) & STATE_RX_FULL != 0)
    }
}

impl embedded_io::Write for CmsdkUart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        for &b in buf {
            self.write_byte(b);
        }
        Ok(buf.len())
    }

    fn flush(&mut self) -> Result<(), Infallible> {
        // The CMSDK UART has a one-byte transmit buffer and no "shift register empty" flag that
        // QEMU models; waiting for the buffer to drain is the closest flush.
        while self.read_reg(STATE) & STATE_TX_FULL != 0 {
            core::hint::spin_loop();
        }
        Ok(())
    }
}

impl embedded_io::WriteReady for CmsdkUart {
    fn write_ready(&mut self) -> Result<bool, Infallible> {
        Ok(self.read_reg(STATE) & STATE_TX_FULL == 0)
    }
}
