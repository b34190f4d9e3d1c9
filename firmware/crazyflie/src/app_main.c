/* The app layer's entry: the controller needs no task of its own, so it
 * sleeps (the stabilizer calls controllerOutOfTree). */
#include "FreeRTOS.h"
#include "app.h"
#include "task.h"

void appMain(void) {
  while (1) {
    vTaskDelay(M2T(2000));
  }
}
