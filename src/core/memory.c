/* Memory handed to the caller (camproj/memory.h): every such buffer comes from malloc. */
#include "camproj/memory.h"

#include <stdlib.h>

void camproj_free(void *data)
{
    free(data);
}
