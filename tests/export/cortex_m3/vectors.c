/* Minimal Cortex-M3 vector table: initial stack pointer and reset handler (newlib's _start). */
extern void _start(void);
__attribute__((section(".vectors"), used)) static void (*const vectors[2])(void) = {
    (void (*)(void))0x20400000u, _start
};
