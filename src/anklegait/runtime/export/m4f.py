"""The generated C on the real instruction set: cross-compiled for the Cortex-M4F and run
in the Unicorn CPU emulator.

Target (the seed's RoboMaster A board, per the board's public data): STM32F427, a
Cortex-M4F at 180 MHz with 2 MB flash at ``0x08000000``, 192 KB SRAM at ``0x20000000`` and
64 KB core-coupled memory (CCM, data only) at ``0x10000000`` (the linker script
:data:`LINKER_LD`; the image maps 256 KB at the SRAM address as before, so a model that
overflows the real 192 KB is reported by ``ram_bytes``, not refused by the linker).
:func:`build_m4f` compiles the model and a small harness with ``arm-none-eabi-gcc
-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard -O2 -ffreestanding
-fstack-usage`` and links a bare image (vector table, ``.text``/``.rodata`` in flash,
``.data`` and ``.ccmdata`` in RAM with their initial image in flash, ``.bss`` in RAM, no C
library). Initialised RAM (weights placed in SRAM or CCM) is what a firmware's start-up
code copies from flash before ``main``; the emulator does the same by writing each loadable
segment at its load address (flash) and at its run address (RAM). :class:`M4FEmulator`
loads the segments into Unicorn (``UC_ARCH_ARM``, ``UC_MODE_THUMB | UC_MODE_MCLASS``, CPU
model Cortex-M4, FPU enabled via CPACR/FPEXC), calls the harness functions and counts every
executed instruction with a block hook; instructions are classified once per translation
block with Capstone and priced by :mod:`anklegait.runtime.export.cycles`.
"""

from __future__ import annotations

import re
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from anklegait._extras import require
from anklegait.errors import AnkleGaitError, ParameterError
from anklegait.runtime.export.cgen import HEADER_NAME, OUTPUTS, SOURCE_NAME
from anklegait.runtime.export.cycles import BlockCost, CycleModel, FlashCache, price_block
from anklegait.runtime.export.host import time_us
from anklegait.runtime.export.toolchain import M4F_FLAGS, require_arm_toolchain, run_tool

FLASH_BASE = 0x0800_0000
FLASH_SIZE = 2 * 1024 * 1024
RAM_BASE = 0x2000_0000
RAM_SIZE = 256 * 1024
CCM_BASE = 0x1000_0000
CCM_SIZE = 64 * 1024
STACK_TOP = RAM_BASE + RAM_SIZE
#: Bytes below the stack top painted before a step to measure the stack actually used.
STACK_PAINT = 16 * 1024
_PAINT = 0xA5

LINKER_LD = f"""/* STM32F427 (RoboMaster A board, public data): 2 MB flash, 256 KB RAM. */
MEMORY
{{
    FLASH (rx) : ORIGIN = 0x{FLASH_BASE:08X}, LENGTH = {FLASH_SIZE // 1024}K
    RAM (rwx)  : ORIGIN = 0x{RAM_BASE:08X}, LENGTH = {RAM_SIZE // 1024}K
    CCM (rw)   : ORIGIN = 0x{CCM_BASE:08X}, LENGTH = {CCM_SIZE // 1024}K
}}
ENTRY(Reset_Handler)
SECTIONS
{{
    .isr_vector : {{ KEEP(*(.isr_vector)) }} > FLASH
    .text : {{ *(.text*) }} > FLASH
    .rodata : {{ *(.rodata*) }} > FLASH
    .data : {{ *(.data*) }} > RAM AT > FLASH
    .ccmdata : {{ *(.ccmdata*) }} > CCM AT > FLASH
    .bss (NOLOAD) : {{ *(.bss*) *(COMMON) }} > RAM
}}
"""

HARNESS_C = f"""/* Emulation harness: fixed buffers the emulator reads and writes. */
#include <stdint.h>
#include "{HEADER_NAME}"

ag_state_t g_state;
float g_imu[AG_N_IMU];
float g_x[AG_N_INPUTS];
float g_out[AG_N_OUT];
float g_y[AG_N_TARGETS];
uint32_t g_time_us;
int32_t g_ret;

void h_init(void) {{ ag_init(&g_state); }}
void h_step(void) {{ g_ret = ag_step(&g_state, g_time_us, g_imu, g_out); }}
void h_window(void) {{ ag_forward_window(g_x, g_out); }}
void h_targets(void) {{ ag_forward_targets(g_x, g_y); }}
void Reset_Handler(void);
void Reset_Handler(void) {{ for (;;) {{ }} }}
__attribute__((section(".isr_vector"), used)) void (*const g_vectors[2])(void) = {{
    (void (*)(void))0x{STACK_TOP:08X}u, Reset_Handler}};
"""


class ElfError(AnkleGaitError, ValueError):
    """The linked image is not the 32-bit little-endian ELF this module reads."""


@dataclass(frozen=True)
class Elf32:
    """The parts of an ELF32 image the emulator needs: loadable segments and symbols."""

    segments: tuple[tuple[int, int, bytes], ...]  # (run address, load address, bytes)
    symbols: dict[str, tuple[int, int]]  # name -> (value, size)
    sections: dict[str, tuple[int, int]]  # name -> (address, size)

    @staticmethod
    def read(path: Path) -> Elf32:
        """Parse ``path``."""
        d = path.read_bytes()
        if d[:4] != b"\x7fELF" or d[4] != 1 or d[5] != 1:
            raise ElfError(f"{path}: not a 32-bit little-endian ELF")
        phoff, shoff = struct.unpack_from("<II", d, 0x1C)
        phnum = struct.unpack_from("<H", d, 0x2C)[0]
        shnum, shstrndx = struct.unpack_from("<HH", d, 0x30)
        segs = []
        for i in range(phnum):
            p_type, off, va, pa, filesz, _m, _f, _a = struct.unpack_from("<8I", d, phoff + 32 * i)
            if p_type == 1 and filesz:
                segs.append((va, pa, d[off : off + filesz]))
        secs = [struct.unpack_from("<10I", d, shoff + 40 * i) for i in range(shnum)]

        def name(table: tuple[int, ...], idx: int) -> str:
            start = table[4] + idx
            return d[start : d.index(b"\0", start)].decode()

        shstr = secs[shstrndx]
        sections = {name(shstr, s[0]): (s[3], s[5]) for s in secs}
        symbols: dict[str, tuple[int, int]] = {}
        for s in secs:
            if s[1] != 2:  # SHT_SYMTAB
                continue
            strtab = secs[s[6]]
            for off in range(s[4], s[4] + s[5], 16):
                n, value, size = struct.unpack_from("<III", d, off)
                if n:
                    symbols[name(strtab, n)] = (value, size)
        return Elf32(tuple(segs), symbols, sections)


@dataclass(frozen=True)
class M4FBuild:
    """A linked Cortex-M4F image and what the linker and compiler report about it."""

    elf: Path
    text_bytes: int
    rodata_bytes: int
    bss_bytes: int
    #: initialised RAM (``.data`` in SRAM, ``.ccmdata`` in CCM): also stored in flash
    data_bytes: int
    ccm_bytes: int
    state_bytes: int
    stack_bound_bytes: int
    stack_by_function: dict[str, int] = field(default_factory=dict)


def build_m4f(directory: str | Path) -> M4FBuild:
    """Cross-compile ``directory``'s model source with the harness and link an image."""
    d = Path(directory)
    bindir = require_arm_toolchain()
    gcc = str(bindir / "arm-none-eabi-gcc")
    (d / "m4f_harness.c").write_text(HARNESS_C)
    (d / "stm32f427.ld").write_text(LINKER_LD)
    objs = []
    for src in (SOURCE_NAME, "m4f_harness.c"):
        obj = d / (Path(src).stem + ".m4f.o")
        flags = [*M4F_FLAGS, "-ffunction-sections", "-fdata-sections", "-fcallgraph-info=su"]
        run_tool([gcc, *flags, "-c", src, "-o", obj.name], cwd=d)
        objs.append(obj.name)
    elf = d / "anklegait_m4f.elf"
    link = [gcc, "-mcpu=cortex-m4", "-mthumb", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"]
    roots = [f"-Wl,--undefined={fn}" for fn in ("h_init", "h_step", "h_window", "h_targets")]
    link += ["-nostdlib", "-Wl,--gc-sections", *roots, "-T", "stm32f427.ld", *objs, "-o", elf.name]
    run_tool(link, cwd=d)
    image = Elf32.read(elf)
    frames = asm_frames((d / SOURCE_NAME).read_text())
    stack, per_fn = stack_bound(sorted(d.glob("*.m4f.ci")), root="h_step", extra=frames)
    sec = image.sections
    return M4FBuild(
        elf=elf,
        text_bytes=sec.get(".text", (0, 0))[1] + sec.get(".isr_vector", (0, 0))[1],
        rodata_bytes=sec.get(".rodata", (0, 0))[1],
        bss_bytes=sec.get(".bss", (0, 0))[1],
        data_bytes=sec.get(".data", (0, 0))[1],
        ccm_bytes=sec.get(".ccmdata", (0, 0))[1],
        state_bytes=image.symbols["g_state"][1],
        stack_bound_bytes=stack,
        stack_by_function=per_fn,
    )


_ASM_FRAME = re.compile(r"/\* AG_ASM_FRAME (\w+) (\d+) \*/")


def asm_frames(source: str) -> dict[str, int]:
    """Stack bytes of the source's assembly functions, from their ``AG_ASM_FRAME`` comments
    (GCC gives a naked function a frame of 0: its pushes are in the assembly)."""
    return {name: int(n) for name, n in _ASM_FRAME.findall(source)}


_NODE = re.compile(r'node: \{ title: "([^"]+)" label: "[^"]*\\n(\d+) bytes')
_EDGE = re.compile(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"')


def stack_bound(
    callgraphs: list[Path], root: str, extra: dict[str, int] | None = None
) -> tuple[int, dict[str, int]]:
    """Worst-case stack (bytes) of ``root`` from GCC's ``-fcallgraph-info=su`` files: the
    deepest call path's sum of the functions' static frames (the code has no recursion,
    no alloca and no variable-length arrays, so every frame is static). ``extra``: frames
    GCC does not know (the assembly kernels), which replace its figure."""
    frames: dict[str, int] = {}
    edges: dict[str, set[str]] = {}
    for path in callgraphs:
        text = path.read_text()
        for title, size in _NODE.findall(text):
            frames[_short(title)] = int(size)
        for src, dst in _EDGE.findall(text):
            edges.setdefault(_short(src), set()).add(_short(dst))
    for fn, size in (extra or {}).items():
        frames[fn] = max(frames.get(fn, 0), size)

    def depth(fn: str, seen: frozenset[str]) -> int:
        if fn in seen:
            raise ParameterError(f"stack_bound: recursion through {fn}")
        below = [depth(c, seen | {fn}) for c in edges.get(fn, ())]
        return frames.get(fn, 0) + max(below, default=0)

    return depth(root, frozenset()), frames


def _short(title: str) -> str:
    return title.rsplit(":", 1)[-1]


@dataclass
class StepStats:
    """Executed instructions and modelled cycles of one emulated call."""

    instructions: int = 0
    cycles: float = 0.0
    by_class: dict[str, int] = field(default_factory=dict)
    flash_data_misses: int = 0
    fetch_misses: int = 0
    taken_branches: int = 0
    traced: bool = False


class M4FEmulator:
    """The image running in Unicorn; one call of the harness per :meth:`step`."""

    def __init__(self, build: M4FBuild, model: CycleModel | None = None) -> None:
        uc = require("unicorn", "mcu")
        arm = require("unicorn.arm_const", "mcu")
        cs = require("capstone", "mcu")
        self.build = build
        self.cost = model or CycleModel()
        self.image = Elf32.read(build.elf)
        self._uc_mod = uc
        self.mu: Any = uc.Uc(
            uc.UC_ARCH_ARM, uc.UC_MODE_THUMB | uc.UC_MODE_MCLASS, cpu=arm.UC_CPU_ARM_CORTEX_M4
        )
        self.mu.mem_map(FLASH_BASE, FLASH_SIZE, uc.UC_PROT_READ | uc.UC_PROT_EXEC)
        self.mu.mem_map(RAM_BASE, RAM_SIZE, uc.UC_PROT_ALL)
        self.mu.mem_map(CCM_BASE, CCM_SIZE, uc.UC_PROT_READ | uc.UC_PROT_WRITE)
        for run_addr, load_addr, data in self.image.segments:
            self.mu.mem_write(load_addr, data)  # the flash image
            if run_addr != load_addr:
                self.mu.mem_write(run_addr, data)  # the start-up code's copy into RAM
        # FPU on: CPACR CP10/CP11 full access, FPEXC.EN (what a reset handler does).
        self.mu.reg_write(arm.UC_ARM_REG_C1_C0_2, 0xF << 20)
        self.mu.reg_write(arm.UC_ARM_REG_FPEXC, 1 << 30)
        self._arm = arm
        self._cs = cs.Cs(cs.CS_ARCH_ARM, cs.CS_MODE_THUMB | cs.CS_MODE_MCLASS)
        self._blocks: dict[tuple[int, int], BlockCost] = {}
        self._stats = StepStats()
        self._counts: dict[tuple[int, int], int] = {}
        self._traced = False
        self._flash = FlashCache(self.cost)
        self._prev_end = -1
        self._stop = self.image.symbols["Reset_Handler"][0] & ~1
        self.mu.hook_add(uc.UC_HOOK_BLOCK, self._on_block)
        self._data_hook: Any = None
        self.max_stack_bytes = 0

    # ------------------------------------------------------------------ hooks
    def _on_block(self, _mu: Any, address: int, size: int, _data: Any) -> None:
        """Every block: count it (priced after the call)."""
        key = (address, size)
        self._counts[key] = self._counts.get(key, 0) + 1
        if self._traced:
            self._trace_block(address, size)

    def _trace_block(self, address: int, size: int) -> None:
        st = self._stats
        if self._prev_end >= 0 and address != self._prev_end:
            st.taken_branches += 1  # the previous block ended in a taken branch
        self._prev_end = address + size
        if address < FLASH_BASE + FLASH_SIZE:
            st.fetch_misses += self._flash.fetch(address, size)

    def _on_flash_read(self, _mu: Any, _access: int, address: int, size: int, *_: Any) -> None:
        self._stats.flash_data_misses += self._flash.data(address, size)

    def _price(self, key: tuple[int, int]) -> BlockCost:
        block = self._blocks.get(key)
        if block is None:
            code = bytes(self.mu.mem_read(key[0], key[1]))
            block = price_block(self._cs, code, key[0], self.cost)
            self._blocks[key] = block
        return block

    # ------------------------------------------------------------------ calls
    def call(self, symbol: str, traced: bool = True) -> StepStats:
        """Run harness function ``symbol`` to its return; return its statistics.

        Every executed instruction is counted and priced; ``traced`` also follows taken
        branches and the flash caches (slow: a Python callback per flash read).
        """
        uc, arm = self._uc_mod, self._arm
        if traced and self._data_hook is None:
            self._data_hook = self.mu.hook_add(
                uc.UC_HOOK_MEM_READ,
                self._on_flash_read,
                begin=FLASH_BASE,
                end=FLASH_BASE + FLASH_SIZE - 1,
            )
            self.mu.ctl_flush_tb()  # blocks translated before the hook would not call it
        elif not traced and self._data_hook is not None:
            self.mu.hook_del(self._data_hook)
            self._data_hook = None
            self.mu.ctl_flush_tb()
        self._traced = traced
        self._stats = StepStats()
        self._counts = {}
        self._prev_end = -1
        self.mu.mem_write(STACK_TOP - STACK_PAINT, bytes([_PAINT]) * STACK_PAINT)
        self.mu.reg_write(arm.UC_ARM_REG_SP, STACK_TOP)
        self.mu.reg_write(arm.UC_ARM_REG_LR, self._stop | 1)
        entry = self.image.symbols[symbol][0] | 1
        self.mu.emu_start(entry, self._stop, count=50_000_000)
        painted = bytes(self.mu.mem_read(STACK_TOP - STACK_PAINT, STACK_PAINT))
        used = STACK_PAINT - next((i for i, b in enumerate(painted) if b != _PAINT), STACK_PAINT)
        self.max_stack_bytes = max(self.max_stack_bytes, used)
        st = self._stats
        for key, n in self._counts.items():
            block = self._price(key)
            st.instructions += n * block.n_instructions
            st.cycles += n * block.cycles
            for cls, k in block.by_class.items():
                st.by_class[cls] = st.by_class.get(cls, 0) + n * k
        st.traced = traced
        st.cycles += self._extra_cycles(st)
        return st

    def _extra_cycles(self, st: StepStats) -> float:
        """Taken-branch refills and flash wait states on top of the instructions' cycles."""
        stalls = self.cost.flash_wait_states * (st.flash_data_misses + st.fetch_misses)
        return float(stalls + self.cost.branch_taken_extra * st.taken_branches)

    def _write_floats(self, symbol: str, values: NDArray[np.floating]) -> None:
        addr = self.image.symbols[symbol][0]
        self.mu.mem_write(addr, np.ascontiguousarray(values, dtype="<f4").tobytes())

    def _read_out(self) -> NDArray[np.float32]:
        addr = self.image.symbols["g_out"][0]
        raw = bytes(self.mu.mem_read(addr, 4 * len(OUTPUTS)))
        return np.frombuffer(raw, dtype="<f4").astype(np.float32)

    def run(
        self,
        time_s: NDArray[np.floating],
        imu: NDArray[np.floating],
        traced_steps: int = 2,
    ) -> tuple[NDArray[np.float32], NDArray[np.int32], list[StepStats]]:
        """Stream ``(n, 6)`` samples from a fresh state: outputs, health codes and per-step
        statistics.

        Instructions are counted on every step. Taken branches and flash cache misses are
        traced on the first ``traced_steps`` steps (a Python callback per flash read is
        slow); later steps add the last traced step's stall cycles, since the weights and
        the code are read in the same order every step.
        """
        self.call("h_init", traced=False)
        outs = np.empty((len(imu), len(OUTPUTS)), dtype=np.float32)
        health = np.empty(len(imu), dtype=np.int32)
        stats: list[StepStats] = []
        last = StepStats()
        t_us = time_us(time_s)
        t_addr = self.image.symbols["g_time_us"][0]
        ret_addr = self.image.symbols["g_ret"][0]
        for i, sample in enumerate(np.asarray(imu, dtype=np.float32)):
            self._write_floats("g_imu", sample)
            self.mu.mem_write(t_addr, struct.pack("<I", int(t_us[i])))
            traced = i < traced_steps
            st = self.call("h_step", traced=traced)
            if traced:
                last = st
            else:
                st.flash_data_misses, st.fetch_misses = last.flash_data_misses, last.fetch_misses
                st.taken_branches = last.taken_branches
                st.cycles += self._extra_cycles(st)
            outs[i] = self._read_out()
            health[i] = struct.unpack("<i", bytes(self.mu.mem_read(ret_addr, 4)))[0]
            stats.append(st)
        return outs, health, stats

    def forward_targets(self, x: NDArray[np.floating], n_targets: int) -> NDArray[np.float32]:
        """``ag_forward_targets`` on raw windows ``(n, n_inputs)``: normalised network
        outputs ``(n, n_targets)``."""
        w = np.atleast_2d(np.asarray(x, dtype=np.float32))
        outs = np.empty((len(w), n_targets), dtype=np.float32)
        addr = self.image.symbols["g_y"][0]
        for i, row in enumerate(w):
            self._write_floats("g_x", row)
            self.call("h_targets", traced=False)
            outs[i] = np.frombuffer(bytes(self.mu.mem_read(addr, 4 * n_targets)), dtype="<f4")
        return outs

    def forward_windows(self, x: NDArray[np.floating]) -> NDArray[np.float32]:
        """``ag_forward_window`` on raw windows ``(n, n_inputs)``."""
        w = np.atleast_2d(np.asarray(x, dtype=np.float32))
        outs = np.empty((len(w), len(OUTPUTS)), dtype=np.float32)
        for i, row in enumerate(w):
            self._write_floats("g_x", row)
            self.call("h_window", traced=False)
            outs[i] = self._read_out()
        return outs
